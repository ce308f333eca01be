// Two real Kinect frames (tests/data/real: PCL's grabber test sequence, BSD-3-Clause; a carpeted floor, a
// closed laptop on its edge, a small cardboard box, chairs and boxes in the background; no catalog object):
// the floor is found as the support plane (checked against the raw frame: the points within 2 cm of it),
// the background beyond the workspace is cropped, the laptop and the box remain, and no cluster is claimed as
// a catalog object.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "perception_test_support.hpp"
#include "tipgrasp/perception/cloud_io.hpp"
#include "tipgrasp/perception/perceive.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::perception;

TEST(RealFrames, TheFloorTheLaptopAndTheBoxAndNoCatalogObject) {
  const auto library = ObjectLibrary::build(
      test::catalog(), {"rivella", "box", "jug", "ball", "glue", "crayola", "cheezit", "toblerone"});
  for (const std::string name : {"frame_20121214T142256.068683.pcd", "frame_20121214T142256.332395.pcd"}) {
    const Frame frame = readCloudFile(std::string(TIPGRASP_TEST_DATA_DIR) + "/real/" + name);
    ASSERT_TRUE(frame.organized()) << name;
    EXPECT_LT(frame.numValid(), frame.numPoints()) << name;  // a real Kinect frame has holes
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
  }
}

}  // namespace
