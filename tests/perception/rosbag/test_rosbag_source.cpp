// ROS bags of sensor_msgs/PointCloud2: frames replayed in order with their points, colours and stamps; a
// chosen topic; bags without clouds and corrupt bags refused with a clear error.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/perception/frame_source.hpp"
#include "tipgrasp/perception/sensor_sources.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::perception;
namespace fs = std::filesystem;

// An organized w x h cloud with x, y, z, rgb (float32 packed, as PCL and the openni driver write it) and a
// 4-byte pad, so field offsets and point_step are exercised. Every 5th point is NaN.
sensor_msgs::PointCloud2 makeCloud(std::uint32_t w, std::uint32_t h, float shift, double stamp) {
  sensor_msgs::PointCloud2 m;
  m.header.stamp.fromSec(stamp);
  m.header.frame_id = "camera_depth_optical_frame";
  m.width = w;
  m.height = h;
  const char* names[] = {"x", "y", "z", "rgb"};
  for (int i = 0; i < 4; ++i) {
    sensor_msgs::PointField f;
    f.name = names[i];
    f.offset = static_cast<std::uint32_t>(4 * i + (i == 3 ? 4 : 0));
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    m.fields.push_back(f);
  }
  m.point_step = 20;
  m.row_step = m.point_step * w;
  m.is_bigendian = false;
  m.is_dense = false;
  m.data.assign(static_cast<std::size_t>(m.row_step) * h, 0);
  for (std::uint32_t i = 0; i < w * h; ++i) {
    float xyz[3] = {0.001f * static_cast<float>(i % w), 0.002f * static_cast<float>(i / w), 1.0f + shift};
    if (i % 5 == 0) xyz[0] = xyz[1] = xyz[2] = std::numeric_limits<float>::quiet_NaN();
    const std::uint32_t rgb = (i % 256u) << 16 | ((2 * i) % 256u) << 8 | ((3 * i) % 256u);
    std::uint8_t* p = m.data.data() + static_cast<std::size_t>(i) * m.point_step;
    std::memcpy(p, xyz, 12);
    std::memcpy(p + 16, &rgb, 4);
  }
  return m;
}

fs::path tempDir(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("tipgrasp_rosbag_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(RosbagSource, ReplaysPointCloud2MessagesInOrder) {
  ASSERT_TRUE(rosbagSupported());
  const auto dir = tempDir("replay");
  {
    rosbag::Bag bag((dir / "s.bag").string(), rosbag::bagmode::Write);
    for (int k = 0; k < 3; ++k) {
      const double t = 100.0 + 0.5 * k;
      bag.write("/camera/depth_registered/points", ros::Time(t), makeCloud(8, 6, 0.1f * k, t));
      bag.write("/other/points", ros::Time(t), makeCloud(2, 1, 5.0f, t));
    }
  }
  auto src = openFrameSource((dir / "s.bag").string(), "/camera/depth_registered/points");
  ASSERT_EQ(src->size(), 3u);
  EXPECT_EQ(src->describe()["topic"], "/camera/depth_registered/points");
  for (int k = 0; k < 3; ++k) {
    const auto f = src->next();
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->width, 8);
    EXPECT_EQ(f->height, 6);
    EXPECT_NEAR(f->timestamp, 100.0 + 0.5 * k, 1e-6);
    ASSERT_EQ(f->rgb.size(), 3u * 48u);
    for (std::uint32_t i = 0; i < 48; ++i) {
      const auto col = static_cast<Eigen::Index>(i);
      if (i % 5 == 0) {
        EXPECT_FALSE(f->points_C.col(col).allFinite());
        continue;
      }
      EXPECT_FLOAT_EQ(f->points_C(0, col), 0.001f * static_cast<float>(i % 8));
      EXPECT_FLOAT_EQ(f->points_C(1, col), 0.002f * static_cast<float>(i / 8));
      EXPECT_FLOAT_EQ(f->points_C(2, col), 1.0f + 0.1f * k);
      EXPECT_EQ(f->rgb[3 * i], i % 256u);
      EXPECT_EQ(f->rgb[3 * i + 1], (2 * i) % 256u);
      EXPECT_EQ(f->rgb[3 * i + 2], (3 * i) % 256u);
    }
  }
  EXPECT_FALSE(src->next().has_value());
  // Without a topic: the first PointCloud2 topic of the bag.
  EXPECT_EQ(openFrameSource((dir / "s.bag").string())->size(), 3u);
  fs::remove_all(dir);
}

TEST(RosbagSource, BagsWithoutCloudsAndCorruptBagsAreRefused) {
  const auto dir = tempDir("bad");
  {
    rosbag::Bag bag((dir / "empty.bag").string(), rosbag::bagmode::Write);
  }
  EXPECT_THROW(openFrameSource((dir / "empty.bag").string()), FileError);
  {
    rosbag::Bag bag((dir / "s.bag").string(), rosbag::bagmode::Write);
    bag.write("/points", ros::Time(1.0), makeCloud(4, 4, 0, 1.0));
  }
  try {
    openFrameSource((dir / "s.bag").string(), "/no/such/topic");
    ADD_FAILURE() << "a missing topic was accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("/points"), std::string::npos) << e.what();  // names what the bag has
  }
  // Truncated in the middle: refused when opened or when the message is read, never a crash.
  const auto size = fs::file_size(dir / "s.bag");
  fs::resize_file(dir / "s.bag", size / 2);
  EXPECT_THROW(
      {
        auto src = openFrameSource((dir / "s.bag").string());
        while (src->next()) {
        }
      },
      FileError);
  std::ofstream(dir / "junk.bag") << "not a bag at all";
  EXPECT_THROW(openFrameSource((dir / "junk.bag").string()), FileError);
  EXPECT_THROW(openFrameSource((dir / "missing.bag").string()), FileError);
  fs::remove_all(dir);
}

}  // namespace
