#include <gtest/gtest.h>

#include "tipgrasp/apps/grasp_commands.hpp"
#include "tipgrasp/core/error.hpp"

namespace {

using namespace tipgrasp;

TEST(GraspCommands, QualityReportOfATetrahedronGrasp) {
  // Four contacts at the vertices of a regular tetrahedron on a 5 cm sphere: force closure.
  const double s = 0.05 / std::sqrt(3.0);
  Json in = {{"com", {0, 0, 0}}, {"contacts", Json::array()}};
  for (const auto& d : {Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1, -1, -1), Eigen::Vector3d(-1, 1, -1),
                        Eigen::Vector3d(-1, -1, 1)})
    in["contacts"].push_back({{"p", {s * d.x(), s * d.y(), s * d.z()}}, {"n", {d.x(), d.y(), d.z()}}});
  const Json out = apps::qualityReport(in, grasping::GraspQualityOptions{});
  EXPECT_TRUE(out["force_closure"].get<bool>());
  EXPECT_GT(out["q1"].get<double>(), 0.0);
  EXPECT_EQ(out["params"]["cone_edges"], 8);
  // Two of them only: not force closure.
  in["contacts"].erase(2);
  in["contacts"].erase(2);
  EXPECT_FALSE(apps::qualityReport(in, grasping::GraspQualityOptions{})["force_closure"].get<bool>());
}

TEST(GraspCommands, MalformedContactsAreRefused) {
  EXPECT_THROW(apps::qualityReport(Json{{"contacts", Json::array()}}, {}), InvalidArgument);  // no com
  EXPECT_THROW(apps::qualityReport(Json{{"com", {0, 0, 0}}}, {}), InvalidArgument);
  EXPECT_THROW(
      apps::qualityReport(Json{{"com", {0, 0, 0}}, {"contacts", {{{"p", {0, 0}}, {"n", {0, 0, 1}}}}}}, {}),
      InvalidArgument);
  EXPECT_THROW(apps::readContactsFile("/no/such/file.json"), FileError);
}

}  // namespace
