#include <gtest/gtest.h>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/json.hpp"

namespace {

using namespace tipgrasp;

TEST(Json, PoseIsRowMajor4x4) {
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(1, 2, 3);
  const Json j = toJson(X);
  ASSERT_EQ(j.size(), 4u);
  EXPECT_NEAR(j[0][1].get<double>(), -1.0, 1e-15);  // R(0,1) = -sin 90°
  EXPECT_NEAR(j[1][0].get<double>(), 1.0, 1e-15);
  EXPECT_EQ(j[0][3].get<double>(), 1.0);
  EXPECT_EQ(j[2][3].get<double>(), 3.0);
  EXPECT_EQ(j[3], Json::array({0.0, 0.0, 0.0, 1.0}));
}

TEST(Json, ContactRoundTripNormalizesTheNormal) {
  const Json j = {{"p", {0.1, 0.2, 0.3}}, {"n", {0.0, 0.0, 2.0}}};
  const Contact c = contactFromJson(j, "test");
  EXPECT_EQ(c.p, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(c.n, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(toJson(c)["p"], j["p"]);
}

TEST(Json, MalformedContactsGiveMessagesThatSayWhere) {
  EXPECT_THROW(contactFromJson(Json{{"p", {1, 2}}, {"n", {0, 0, 1}}}, "c[0]"), InvalidArgument);
  EXPECT_THROW(contactFromJson(Json{{"p", {1, 2, 3}}, {"n", {0, 0, 0}}}, "c[0]"), InvalidArgument);
  EXPECT_THROW(contactFromJson(Json{{"p", {1, 2, 3}}}, "c[0]"), InvalidArgument);
  try {
    contactFromJson(Json{{"p", {1, "x", 3}}, {"n", {0, 0, 1}}}, "contacts[2]");
    FAIL();
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("contacts[2].p"), std::string::npos) << m;
    EXPECT_NE(m.find("expected"), std::string::npos) << m;
  }
}

}  // namespace

namespace {

TEST(Json, FormatKeepsNumberArraysOnOneLineAndRoundTrips) {
  tipgrasp::Json j;
  j["hand"] = "sdh";
  j["q"] = {0.0, 0.5, -1.25};
  j["X"] = tipgrasp::toJson(tipgrasp::Pose::Identity());
  j["tips"] = tipgrasp::Json::array({tipgrasp::Json{{"p", {1, 2, 3}}}});
  const std::string s = tipgrasp::formatJson(j);
  EXPECT_NE(s.find("\"q\": [0.0, 0.5, -1.25]"), std::string::npos) << s;
  EXPECT_NE(s.find("[[1.0, 0.0, 0.0, 0.0], [0.0, 1.0"), std::string::npos) << s;
  EXPECT_LT(s.find("\"hand\""), s.find("\"q\""));  // insertion order kept
  EXPECT_EQ(tipgrasp::Json::parse(s), j);
}

}  // namespace
