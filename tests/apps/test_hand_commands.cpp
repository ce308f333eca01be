#include <gtest/gtest.h>

#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/core/error.hpp"

namespace {

using namespace tipgrasp;

TEST(HandCommands, FkReportHasTheDocumentedShape) {
  const auto hand = apps::loadHand("sdh");
  const Json j = apps::forwardKinematicsReport(hand, hand.openConfiguration());
  EXPECT_EQ(j["hand"], "schunk_sdh");
  EXPECT_EQ(j["q"].size(), 7u);
  ASSERT_EQ(j["fingertips"].size(), 3u);
  for (const auto& t : j["fingertips"]) {
    EXPECT_EQ(t["p"].size(), 3u);
    EXPECT_EQ(t["n"].size(), 3u);
  }
  EXPECT_FALSE(j["self_collision"].get<bool>());
  Eigen::VectorXd q(7);
  q << M_PI / 2, 0.2, 1.2, 0.0, 0.0, 0.2, 1.2;
  const Json c = apps::forwardKinematicsReport(hand, q);
  EXPECT_TRUE(c["self_collision"].get<bool>());
  EXPECT_FALSE(c["colliding_links"].empty());
}

TEST(HandCommands, UnknownHandListsTheBundledOnes) {
  try {
    apps::resolveHandPath("nohand");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("sdh"), std::string::npos) << e.what();
  }
  EXPECT_THROW(apps::resolveHandPath("/no/such/hand.urdf"), FileError);
}

TEST(HandCommands, NumberListsAreParsedStrictly) {
  EXPECT_EQ(apps::parseNumberList("1, -2.5,3e-1", "--q"), Eigen::Vector3d(1, -2.5, 0.3));
  EXPECT_THROW(apps::parseNumberList("1,x,3", "--q"), InvalidArgument);
  EXPECT_THROW(apps::parseNumberList("1,,3", "--q"), InvalidArgument);
  EXPECT_THROW(apps::parseNumberList("1,2,", "--q"), InvalidArgument);
  EXPECT_THROW(apps::parseNumberList("1,nan", "--q"), InvalidArgument);
}

TEST(HandCommands, OutOfLimitConfigurationIsRefused) {
  const auto hand = apps::loadHand("sdh");
  EXPECT_THROW(apps::forwardKinematicsReport(hand, Eigen::VectorXd::Constant(7, 2.0)), InvalidArgument);
  EXPECT_THROW(apps::forwardKinematicsReport(hand, Eigen::VectorXd::Zero(6)), InvalidArgument);
}

TEST(HandCommands, DescriptionListsJointsAndFingertips) {
  const Json j = apps::handDescription(apps::loadHand("sdh"));
  EXPECT_EQ(j["dof"], 7);
  EXPECT_EQ(j["fingertip_count"], 3);
  EXPECT_EQ(j["mimic_joints"].size(), 1u);
  EXPECT_EQ(j["mimic_joints"][0]["source"], "sdh_knuckle_joint");
}

}  // namespace
