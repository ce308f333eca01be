// Two real Kinect frames (tests/data/real: PCL's grabber test sequence, BSD-3-Clause; a carpeted floor, a
// laptop seen from behind its open lid, a small cardboard box, chairs and boxes in the background; no catalog
// object): the floor is found as the support plane (checked against the raw frame: the points within 2 cm of
// it), the background beyond the workspace is cropped, the laptop and the box remain, and no cluster is
// claimed as a catalog object. The box is completed as a box, the same in both frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "perception_test_support.hpp"
#include "tipgrasp/perception/cloud_io.hpp"
#include "tipgrasp/perception/perceive.hpp"
#include "tipgrasp/perception/shape_completion.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::perception;

TEST(RealFrames, TheFloorTheLaptopAndTheBoxAndNoCatalogObject) {
  const auto library = ObjectLibrary::build(
      test::catalog(), {"rivella", "box", "jug", "ball", "glue", "crayola", "cheezit", "toblerone"});
  std::vector<Eigen::Vector3d> box_sizes;  // sorted horizontal edges, then height, m
  for (const std::string name : {"frame_20121214T142256.068683.pcd", "frame_20121214T142256.332395.pcd"}) {
    const Frame frame = readCloudFile(std::string(TIPGRASP_TEST_DATA_DIR) + "/real/" + name);
    ASSERT_TRUE(frame.organized()) << name;
    EXPECT_LT(frame.numValid(), frame.numPoints()) << name;  // a real Kinect frame has holes
    // Its colours are kept for later steps: one RGB triple per pixel, not all black.
    ASSERT_EQ(frame.rgb.size(), 3 * static_cast<std::size_t>(frame.numPoints())) << name;
    EXPECT_GT(std::count_if(frame.rgb.begin(), frame.rgb.end(), [](std::uint8_t c) { return c > 0; }),
              static_cast<std::ptrdiff_t>(frame.rgb.size() / 2))
        << name;
    PerceptionOptions options;
    options.build_scene_map = false;
    const auto r = perceive(frame, &library, options);
    ASSERT_EQ(r.segmentation.status, SegmentationStatus::Ok) << name << ": " << r.segmentation.reason;
    // The floor: a third or more of the frame's valid points within 2 cm of the plane, the camera above it.
    const auto& plane = *r.segmentation.table;
    int near = 0;
    for (Eigen::Index i = 0; i < frame.points_C.cols(); ++i)
      if (frame.points_C.col(i).allFinite() &&
          std::abs(plane.distance(frame.points_C.col(i).cast<double>())) < 0.02)
        ++near;
    EXPECT_GT(near, static_cast<int>(frame.numValid() / 3)) << name;
    EXPECT_GT(plane.d, 0.3) << name;  // the camera (C's origin) on the plane's upper side, 0.3 m or more
    // Without the workspace crop the background's chairs and boxes stand on the floor too.
    SegmentationOptions everything;
    everything.workspace_radius = 0.0;
    EXPECT_GE(segmentTabletop(frame, everything).clusters.size(), 4u) << name;
    // Two objects: the laptop and the box, each 10–40 cm across; nothing named.
    ASSERT_EQ(r.objects.size(), 2u) << name;
    for (const auto& o : r.objects) {
      EXPECT_EQ(o.recognition.id, "unknown") << name;
      const auto& c = r.segmentation.clusters[o.cluster];
      const double across = (c.points_C.rowwise().maxCoeff() - c.points_C.rowwise().minCoeff()).maxCoeff();
      EXPECT_GT(across, 0.1) << name;
      EXPECT_LT(across, 0.4) << name;
    }
    // The cardboard box is completed as a box (its faces within 4 mm of the points, its top seen): one
    // cluster of the two, the same box in both frames of the still scene.
    int boxes = 0;
    for (const auto& o : r.objects) {
      const auto c = completeByMirroring(r.segmentation.clusters[o.cluster], plane, frame);
      if (c.method != CompletionMethod::Box) continue;
      ++boxes;
      Eigen::Vector3d size = c.box.size;
      std::sort(size.data(), size.data() + 2);
      box_sizes.push_back(size);
      EXPECT_LT(c.box.rms, 0.004) << name;
    }
    EXPECT_EQ(boxes, 1) << name;
  }
  ASSERT_EQ(box_sizes.size(), 2u);
  EXPECT_LT((box_sizes[0] - box_sizes[1]).cwiseAbs().maxCoeff(), 0.01);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(box_sizes[0](k), 0.05) << k;
    EXPECT_LT(box_sizes[0](k), 0.3) << k;
  }
}

}  // namespace
