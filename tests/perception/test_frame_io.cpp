// Frame I/O: back-projection, PCD/PLY clouds, depth PNGs, recordings, the FrameSource dispatch, bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <limits>

#include "perception_test_support.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/perception/cloud_io.hpp"
#include "tipgrasp/perception/frame_source.hpp"
#include "tipgrasp/perception/recording.hpp"
#include "tipgrasp/perception/sensor_sources.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::perception;
namespace fs = std::filesystem;

TEST(FrameIo, DepthBackProjectionReprojectsToItsPixel) {
  CameraIntrinsics k{8, 6, 500.0, 510.0, 3.7, 2.2};
  std::vector<std::uint16_t> depth(48);
  for (std::size_t i = 0; i < depth.size(); ++i)
    depth[i] = static_cast<std::uint16_t>(i % 7 == 0 ? 0 : 600 + 37 * i);
  const Frame f = depthToFrame(depth, k);
  ASSERT_EQ(f.width, 8);
  ASSERT_EQ(f.height, 6);
  for (int v = 0; v < 6; ++v)
    for (int u = 0; u < 8; ++u) {
      const auto i = static_cast<Eigen::Index>(v * 8 + u);
      const Eigen::Vector3f p = f.points_C.col(i);
      if (depth[static_cast<std::size_t>(i)] == 0) {
        EXPECT_FALSE(p.allFinite());  // no return: NaN, as a Kinect writes it
        continue;
      }
      EXPECT_NEAR(p.z(), 0.001 * depth[static_cast<std::size_t>(i)], 1e-6);
      EXPECT_NEAR(k.fx * p.x() / p.z() + k.cx, u, 1e-4);
      EXPECT_NEAR(k.fy * p.y() / p.z() + k.cy, v, 1e-4);
    }
  EXPECT_EQ(f.numValid(), 48u - 7u);
  EXPECT_THROW(depthToFrame(std::vector<std::uint16_t>(47), k), InvalidArgument);
}

TEST(FrameIo, OrganizedPcdRoundTripKeepsNanPixelsAndColours) {
  const auto s = test::renderScene({"box", "ball"}, 3);
  const auto dir = test::tempDir("pcd");
  writePcd(dir / "f.pcd", s.frame);
  const Frame back = readCloudFile(dir / "f.pcd");
  ASSERT_EQ(back.width, s.frame.width);
  ASSERT_EQ(back.height, s.frame.height);
  ASSERT_EQ(back.rgb.size(), s.frame.rgb.size());
  EXPECT_EQ(back.numValid(), s.frame.numValid());
  for (Eigen::Index i = 0; i < s.frame.points_C.cols(); i += 97) {
    const bool valid = s.frame.points_C.col(i).allFinite();
    ASSERT_EQ(back.points_C.col(i).allFinite(), valid) << i;
    if (valid) {
      EXPECT_EQ(back.points_C.col(i), s.frame.points_C.col(i));
    }
  }
  EXPECT_EQ(back.rgb, s.frame.rgb);
  fs::remove_all(dir);
}

TEST(FrameIo, PlyCloudAndMillimetreDetection) {
  const auto dir = test::tempDir("ply");
  {
    std::ofstream out(dir / "c.ply");
    out << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float "
           "z\nend_header\n"
        << "0 0 800\n100 0 900\n0 100 1000\n";
  }
  EXPECT_THROW(
      {
        try {
          readCloudFile(dir / "c.ply");
        } catch (const FileError& e) {
          EXPECT_NE(std::string(e.what()).find("millimetres"), std::string::npos) << e.what();
          throw;
        }
      },
      FileError);
  const Frame f = readCloudFile(dir / "c.ply", {0.001, 20.0});
  ASSERT_EQ(f.numPoints(), 3u);
  EXPECT_NEAR(f.points_C(2, 2), 1.0, 1e-6);
  EXPECT_FALSE(f.organized());
  fs::remove_all(dir);
}

TEST(FrameIo, BadCloudFilesGiveClearErrors) {
  const auto dir = test::tempDir("bad");
  std::ofstream(dir / "empty.pcd").close();
  std::ofstream(dir / "garbage.pcd") << "this is not a point cloud\n";
  std::ofstream(dir / "noxyz.pcd")
      << "VERSION .7\nFIELDS intensity\nSIZE 4\nTYPE F\nCOUNT 1\nWIDTH 1\nHEIGHT 1\n"
         "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n3\n";
  std::ofstream(dir / "cloud.xyz") << "0 0 0\n";
  for (const char* f : {"empty.pcd", "garbage.pcd", "noxyz.pcd", "missing.pcd", "cloud.xyz"})
    EXPECT_THROW(readCloudFile(dir / f), FileError) << f;
  EXPECT_THROW(openFrameSource((dir / "cloud.xyz").string()), FileError);
  EXPECT_THROW(openFrameSource((dir / "nothing_here").string()), FileError);
  // All NaN (a sensor that saw nothing): a frame without valid points, not an error.
  std::ofstream(dir / "nan.pcd")
      << "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
         "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\nnan nan nan\nnan nan nan\n";
  EXPECT_EQ(readCloudFile(dir / "nan.pcd").numValid(), 0u);
  fs::remove_all(dir);
}

// A file saved from a fuzzer's finding (tests/data/fuzz/cloud_file/).
fs::path fuzzFinding(const std::string& name) {
  return fs::path(TIPGRASP_TEST_DATA_DIR) / "fuzz" / "cloud_file" / name;
}

// readCloudFile's FileError message for `file`; a test failure if it reads the file.
std::string refusalOf(const fs::path& file) {
  try {
    readCloudFile(file);
    ADD_FAILURE() << "read " << file;
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

// A header on which PCL's PCD reader throws std::out_of_range (found by fuzz/targets/cloud_file.cpp), a
// second DATA line as the body's first bytes, is refused with a FileError that names the file, before PCL
// reads it (as any header line after DATA).
TEST(FrameIo, APcdHeaderPclThrowsOnIsRefusedWithAMessage) {
  const fs::path file = fuzzFinding("pcl_header_out_of_range.pcd");
  const std::string why = refusalOf(file);
  EXPECT_NE(why.find(file.string()), std::string::npos) << why;
  EXPECT_NE(why.find("expected the points after DATA, got another header line 'DATA"), std::string::npos)
      << why;
}

TEST(FrameIo, AHeaderLineAfterDataIsRefusedBeforePclReadsIt) {
  // A binary body whose first bytes spell "FIELDS": PCL's reader takes them for a header line and segfaults.
  const fs::path file = fuzzFinding("pcl_header_line_after_data.pcd");
  const std::string why = refusalOf(file);
  EXPECT_EQ(why.rfind(file.string() + ": expected the points after DATA, got another header line 'FIELDS", 0),
            0u)
      << why;
}

// A compressed body stating 3 959 430 912 bytes uncompressed for 192 points of 16 bytes: PCL's reader
// allocated them before comparing (a 4 GB out-of-memory, found by the cloud_file fuzzer's long run); refused
// first. (The real Kinect frames of tests/data/real, compressed as PCL writes them, read: RealFrames.*.)
TEST(FrameIo, ACompressedBodyThatStatesAnotherSizeIsRefusedBeforePclAllocatesIt) {
  const fs::path file = fuzzFinding("pcl_compressed_size_4gb.pcd");
  const std::string why = refusalOf(file);
  EXPECT_EQ(
      why.rfind(file.string() +
                    ": expected a compressed body of 3072 bytes uncompressed (POINTS x point size), got "
                    "3959430912 bytes",
                0),
      0u)
      << why;
}

// A PLY header with "element vertex -01": PCL's reader takes the count as unsigned and allocates 48 GB (the
// cloud_file fuzzer's long run); refused first, as is a count of vertices that cannot fit in the file.
TEST(FrameIo, APlyVertexCountThatIsNegativeOrPastTheFileIsRefused) {
  const fs::path file = fuzzFinding("pcl_ply_vertex_count_negative.ply");
  std::string why = refusalOf(file);
  EXPECT_EQ(why.rfind(file.string() + ": expected a PLY vertex count (a non-negative integer), got '-01'", 0),
            0u)
      << why;
  const auto dir = test::tempDir("ply_count");
  std::ofstream(dir / "many.ply") << "ply\nformat ascii 1.0\nelement vertex 1000\nproperty float x\n"
                                     "property float y\nproperty float z\nend_header\n0 0 0\n";
  why = refusalOf(dir / "many.ply");
  EXPECT_NE(why.find("expected 1000 vertices of at least 6 bytes, got a file of"), std::string::npos) << why;
  fs::remove_all(dir);
}

TEST(FrameIo, DepthPngRoundTripAndEightBitRefused) {
  const auto dir = test::tempDir("png");
  DepthImage d{5, 4, 1, {}};
  for (int i = 0; i < 20; ++i) d.data.push_back(static_cast<std::uint16_t>(i * 3001));
  writeDepthPng(dir / "d.png", d);
  EXPECT_EQ(readDepthPng(dir / "d.png").data, d.data);
  writeLabelPng(dir / "l.png", LabelImage{5, 4, 1, std::vector<std::uint8_t>(20, 7)});
  EXPECT_THROW(readDepthPng(dir / "l.png"), FileError);  // 8-bit: millimetres lost
  EXPECT_THROW(readDepthPng(dir / "none.png"), FileError);
  EXPECT_THROW(writeDepthPng(dir / "x.png", DepthImage{5, 4, 1, std::vector<std::uint16_t>(3)}),
               InvalidArgument);
  fs::remove_all(dir);
}

TEST(FrameIo, RecordingReplaysFramesInOrderWithPosesAndGroundTruth) {
  const auto dir = test::tempDir("rec");
  Rng rng(5);
  const auto scene = makeTabletopScene(test::catalog(), {"box", "ball"}, {}, rng);
  SimulatedRecordingOptions o;
  o.azimuths = {-2.0, -1.0};
  const Recording written = writeSimulatedRecording(dir, scene, o, rng);
  RecordingSource src(dir);
  ASSERT_EQ(src.size(), 2u);
  const auto f0 = src.next(), f1 = src.next();
  ASSERT_TRUE(f0 && f1);
  EXPECT_FALSE(src.next().has_value());
  EXPECT_LT(f0->timestamp, f1->timestamp);
  ASSERT_TRUE(f0->X_WC && f1->X_WC);
  EXPECT_TRUE(
      f1->X_WC->isApprox(lookAtCamera(Eigen::Vector3d(0, 0, 0.05), o.distance, o.elevation, -1.0), 1e-9));
  EXPECT_EQ(f0->width, 640);
  EXPECT_GT(f0->numValid(), 100000u);
  ASSERT_EQ(src.recording().objects.size(), 2u);
  EXPECT_EQ(src.recording().objects[1].id, "ball");
  EXPECT_TRUE(src.recording().objects[1].X_WO.isApprox(scene.objects[1].X_WO, 1e-9));
  EXPECT_EQ(openFrameSource(dir.string())->size(), 2u);
  fs::remove_all(dir);
}

TEST(FrameIo, CorruptRecordingsAreRefusedNamingTheField) {
  const auto dir = test::tempDir("badrec");
  Rng rng(6);
  const auto scene = makeTabletopScene(test::catalog(), {"ball"}, {}, rng);
  SimulatedRecordingOptions o;
  o.azimuths = {-1.0, -0.5};
  writeSimulatedRecording(dir, scene, o, rng);
  std::ifstream in(dir / "recording.json");
  const Json good = Json::parse(in);
  auto expectRefused = [&](Json j, const std::string& needle) {
    std::ofstream(dir / "recording.json") << j.dump();
    try {
      Recording::load(dir);
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  Json j = good;
  j["format"] = "something else";
  expectRefused(j, "format");
  j = good;
  j["frames"][1]["t"] = -1.0;
  expectRefused(j, "increasing");
  j = good;
  j["frames"][0]["depth"] = "depth/missing.png";
  expectRefused(j, "missing");
  j = good;
  j["intrinsics"]["fx"] = -3;
  expectRefused(j, "intrinsics");
  j = good;
  j["frames"][0]["X_WC"][0][0] = 5.0;
  expectRefused(j, "rotation");
  j = good;  // per-frame object poses: one per ground-truth object (here one)
  j["frames"][0]["X_WO"] = Json::array({good["frames"][0]["X_WC"], good["frames"][0]["X_WC"]});
  expectRefused(j, "one pose per ground-truth object (1)");
  // Fields of another type than the format's (the recording fuzzer's long run: a version that is an array
  // escaped nlohmann's type_error): refused naming the field.
  j = good;
  j["version"] = Json::array({1});
  expectRefused(j, "recording.json.version: expected 1, got [1]");
  j = good;
  j["format"] = 7;
  expectRefused(j, "recording.json.format");
  j = good;
  j["ground_truth"]["objects"] = Json::object({{"id", "ball"}});
  expectRefused(j, "recording.json.ground_truth: expected {\"objects\": [...]");
  j = good;
  j["ground_truth"]["table"] = Json::object({{"d", 0.1}});
  expectRefused(j, "recording.json.ground_truth.table: expected {\"normal_W\"");
  j = good;
  j["ground_truth"]["table"] = Json::object({{"normal_W", Json::array({0, 0, 1})}, {"d", "high"}});
  expectRefused(j, "recording.json.ground_truth.table");
  std::ofstream(dir / "recording.json") << "{ not json";
  EXPECT_THROW(Recording::load(dir), FileError);
  fs::remove_all(dir / "recording.json");
  EXPECT_THROW(Recording::load(dir), FileError);
  fs::remove_all(dir);
}

TEST(FrameIo, OptionalSourcesFailClearlyWithoutDeviceOrOption) {
  // No sensor is attached here: with OpenNI2 built in, opening one is a FileError naming the device; without,
  // an InvalidArgument naming the CMake option.
  if (openni2Supported()) {
    EXPECT_THROW(openFrameSource("openni2"), FileError);
  } else {
    EXPECT_THROW(openFrameSource("openni2"), InvalidArgument);
  }
  const auto dir = test::tempDir("bag");
  std::ofstream(dir / "x.bag") << "#ROSBAG V2.0\nthis is not a bag";
  if (rosbagSupported()) {
    EXPECT_THROW(openFrameSource((dir / "x.bag").string()), FileError);
  } else {
    EXPECT_THROW(openFrameSource((dir / "x.bag").string()), InvalidArgument);
  }
  fs::remove_all(dir);
}

}  // namespace
