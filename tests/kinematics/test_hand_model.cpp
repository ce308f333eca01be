#include <gtest/gtest.h>

#include "test_support.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::kinematics;
using test::expectThrowWith;
using test::TempDir;

constexpr const char* kTwoLinkUrdf = R"(<?xml version="1.0"?>
<robot name="tiny">
  <link name="base"/>
  <joint name="a" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="l1"/>
  <joint name="b" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/>MIMIC_B
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="l2"/>
  <joint name="c" type="revolute"><parent link="l2"/><child link="l3"/><axis xyz="0 1 0"/>MIMIC_C
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="l3"/>
</robot>)";
constexpr const char* kTinySidecar = R"({"fingertips": [{"name": "t", "link": "l3", "normal": [1, 0, 0]}]})";

std::string tiny(const std::string& mimic_b, const std::string& mimic_c) {
  std::string s = kTwoLinkUrdf;
  s.replace(s.find("MIMIC_B"), 7, mimic_b);
  s.replace(s.find("MIMIC_C"), 7, mimic_c);
  return s;
}

TEST(HandModel, SdhHasSevenActuatedJointsThreeFingertipsAndOneMimic) {
  const auto& m = test::sdh();
  EXPECT_EQ(m.name(), "schunk_sdh");
  EXPECT_EQ(m.numActuated(), 7);
  EXPECT_EQ(m.numFingertips(), 3);
  EXPECT_EQ(m.links()[0].name, "sdh_palm_link");
  // SDH axis order of the wire protocol (sidecar).
  const std::vector<std::string> order = {"sdh_knuckle_joint",  "sdh_finger_22_joint", "sdh_finger_23_joint",
                                          "sdh_thumb_2_joint",  "sdh_thumb_3_joint",   "sdh_finger_12_joint",
                                          "sdh_finger_13_joint"};
  for (int k = 0; k < 7; ++k) EXPECT_EQ(m.joints()[m.actuatedJoints()[k]].name, order[k]);
  // Limits from the URDF: axis 0 in [0, 90°], the others in [-90°, 90°].
  EXPECT_DOUBLE_EQ(m.lowerLimits()[0], 0.0);
  EXPECT_NEAR(m.upperLimits()[0], M_PI / 2, 1e-9);
  for (int k = 1; k < 7; ++k) {
    EXPECT_NEAR(m.lowerLimits()[k], -M_PI / 2, 1e-9);
    EXPECT_NEAR(m.upperLimits()[k], M_PI / 2, 1e-9);
  }
  int mimics = 0;
  for (const auto& j : m.joints()) {
    if (!j.is_mimic) continue;
    ++mimics;
    EXPECT_EQ(j.name, "sdh_finger_21_joint");
    EXPECT_EQ(j.source, 0);  // the knuckle
    EXPECT_EQ(j.multiplier, 1.0);
    EXPECT_EQ(j.offset, 0.0);
  }
  EXPECT_EQ(mimics, 1);
  EXPECT_EQ(m.joints()[m.jointIndex("sdh_thumb_1_joint")].type, JointType::Fixed);
  EXPECT_EQ(m.links()[m.fingertips()[1].link].name, "sdh_thumb_3_pad_link");
}

TEST(HandModel, MimicChainsComposeMultipliersAndOffsets) {
  // c mimics b (2x + 0.1), b mimics a (-0.5x + 0.2)  =>  c = 2(-0.5 a + 0.2) + 0.1 = -a + 0.5.
  const auto m = HandModel::fromUrdfString(tiny(R"(<mimic joint="a" multiplier="-0.5" offset="0.2"/>)",
                                                R"(<mimic joint="b" multiplier="2" offset="0.1"/>)"),
                                           kTinySidecar);
  ASSERT_EQ(m.numActuated(), 1);
  const auto& c = m.joints()[m.jointIndex("c")];
  EXPECT_EQ(c.source, 0);
  EXPECT_DOUBLE_EQ(c.multiplier, -1.0);
  EXPECT_DOUBLE_EQ(c.offset, 0.5);
}

TEST(HandModel, MimicCycleIsRefused) {
  expectThrowWith<ModelError>(
      [] { HandModel::fromUrdfString(tiny(R"(<mimic joint="c"/>)", R"(<mimic joint="b"/>)"), kTinySidecar); },
      {"cycle", "b -> c -> b"});
}

TEST(HandModel, JointsThatDoNotFormATreeAreRefusedNamingTheJoint) {
  // Checked before urdfdom reads the joints: urdfdom 3.0 leaks the links of a cyclic model, which
  // LeakSanitizer reports in the sanitizer build if urdfdom sees one.
  const auto with = [](const std::string& from, const std::string& to) {
    std::string s = tiny("", "");
    const std::size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? s : s.replace(at, from.size(), to);
  };
  const std::string cycle =
      with(R"(<parent link="base"/>)", R"(<parent link="l3"/>)");  // l1 -> l2 -> l3 -> l1
  expectThrowWith<FileError>(
      [&] { HandModel::fromUrdfString(cycle, kTinySidecar); },
      {"expected links and joints forming a tree", "joint 'a' closing a cycle through link 'l1'"});
  const std::string two_parents = with(R"(<child link="l3"/>)", R"(<child link="l2"/>)");
  expectThrowWith<FileError>([&] { HandModel::fromUrdfString(two_parents, kTinySidecar); },
                             {"joint 'c' giving link 'l2' a second parent (joint 'b' gave it one)"});
  // The fuzzer's input (fuzz/targets/hand_urdf.cpp: URDF, separator, sidecar): the SDH with joint
  // sdh_finger_23_joint's child made its parent.
  const auto refuseFinding = [](const std::string& name, const std::string& message) {
    const std::string input = test::readFile(std::string(TIPGRASP_TEST_DATA_DIR) + "/fuzz/hand_urdf/" + name);
    const std::string separator = "\n--tipgrasp-fuzz-part--\n";
    const std::size_t at = input.find(separator);
    ASSERT_NE(at, std::string::npos) << name;
    expectThrowWith<FileError>(
        [&] { HandModel::fromUrdfString(input.substr(0, at), input.substr(at + separator.size())); },
        {message});
  };
  refuseFinding("urdfdom_leak",
                "joint 'sdh_finger_23_joint' giving link 'sdh_finger_22_link' a second parent");
  // The long run's input: sdh_finger_12_joint's child made its own parent, in a file that is not well-formed
  // XML ('<  r  oigin' on line 234), which urdfdom's TinyXML 1 reads on past: refused as XML first.
  refuseFinding("urdfdom_leak_malformed_xml", "expected a well-formed URDF (XML), got an XML error");
  // The self-loop alone, in well-formed XML: a cycle.
  expectThrowWith<FileError>(
      [&] {
        HandModel::fromUrdfString(with(R"(<child link="l1"/>)", R"(<child link="base"/>)"), kTinySidecar);
      },
      {"joint 'a' closing a cycle through link 'base'"});
}

// A sidecar number past double's range: nlohmann throws out_of_range, not parse_error, which escaped (the
// hand_urdf fuzzer's long run). Refused as JSON that is not valid.
TEST(HandModel, ASidecarNumberPastDoublesRangeIsRefusedAsInvalidJson) {
  expectThrowWith<FileError>([] { HandModel::fromUrdfString(tiny("", ""), R"({"fingertips": 1.3e96263})"); },
                             {"sidecar", "expected valid JSON", "number overflow"});
}

TEST(HandModel, MimicOfAMissingJointIsRefused) {
  expectThrowWith<ModelError>(
      [] { HandModel::fromUrdfString(tiny(R"(<mimic joint="nope"/>)", ""), kTinySidecar); }, {"'nope'"});
}

TEST(HandModel, FingertipNamingAMissingLinkIsRefused) {
  expectThrowWith<ModelError>(
      [] {
        HandModel::fromUrdfString(tiny("", ""),
                                  R"({"fingertips": [{"name": "t", "link": "l9", "normal": [1,0,0]}]})");
      },
      {"'l9'", "base, l1, l2, l3"});
}

TEST(HandModel, SidecarErrorsAreClear) {
  const std::string urdf = tiny("", "");
  expectThrowWith<FileError>([&] { HandModel::fromUrdfString(urdf, "{not json"); }, {"valid JSON"});
  expectThrowWith<ModelError>([&] { HandModel::fromUrdfString(urdf, "{}"); }, {"fingertips"});
  expectThrowWith<ModelError>([&] { HandModel::fromUrdfString(urdf, R"({"fingertips": [{"link": "l3"}]})"); },
                              {"normal"});
  expectThrowWith<ModelError>(
      [&] {
        HandModel::fromUrdfString(urdf, R"({"fingertips": [{"link": "l3", "normal": [1,0,0]}],
                                            "actuated_joints": ["a", "b"]})");
      },
      {"all 3 actuated joints"});
  expectThrowWith<InvalidArgument>(
      [&] {
        HandModel::fromUrdfString(urdf, R"({"fingertips": [{"link": "l3", "normal": [1,0,0]}],
                                            "open_configuration": [0, 0, 5]})");
      },
      {"[-1, 1]", "5"});
}

TEST(HandModel, MissingAndMalformedFilesAreRefused) {
  TempDir dir;
  expectThrowWith<FileError>([&] { HandModel::fromUrdfFile(dir.path() / "nope.urdf"); },
                             {"nope.urdf", "no such file"});
  const auto empty = dir.write("empty.urdf", "");
  dir.write("empty.hand.json", kTinySidecar);
  expectThrowWith<FileError>([&] { HandModel::fromUrdfFile(empty); }, {"empty"});
  const auto bad = dir.write("bad.urdf", "<robot name='x'><link name='a'></robot");
  dir.write("bad.hand.json", kTinySidecar);
  expectThrowWith<FileError>([&] { HandModel::fromUrdfFile(bad); }, {"bad.urdf", "well-formed URDF"});
  const auto lonely = dir.write("lonely.urdf", tiny("", ""));
  expectThrowWith<FileError>([&] { HandModel::fromUrdfFile(lonely); }, {"lonely.hand.json", "sidecar"});
}

TEST(HandModel, ConfigurationChecksSayWhichJointAndWhatRange) {
  const auto& m = test::sdh();
  expectThrowWith<InvalidArgument>([&] { m.checkConfiguration(Eigen::VectorXd::Zero(6)); },
                                   {"7 joint values", "6"});
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q[3] = 2.0;
  expectThrowWith<InvalidArgument>([&] { m.checkConfiguration(q); }, {"sdh_thumb_2_joint", "2.0"});
  q[3] = std::numeric_limits<double>::quiet_NaN();
  expectThrowWith<InvalidArgument>([&] { m.checkConfiguration(q); }, {"finite"});
  q.setZero();
  q[0] = -0.1;  // knuckle below 0
  expectThrowWith<InvalidArgument>([&] { m.checkConfiguration(q); }, {"sdh_knuckle_joint"});
  EXPECT_NO_THROW(m.checkConfiguration(m.openConfiguration()));
}

TEST(HandModel, ContentHashFollowsTheFiles) {
  const std::string a = test::readFile(test::sdhUrdf());
  const std::string s = test::readFile(test::sdhUrdf().replace_extension(".hand.json"));
  std::string b = a;
  b.replace(b.find("0.0865"), 6, "0.0866");
  const auto h1 = HandModel::fromUrdfString(a, s).contentHash();
  EXPECT_EQ(h1, HandModel::fromUrdfString(a, s).contentHash());
  EXPECT_NE(h1, HandModel::fromUrdfString(b, s).contentHash());
  EXPECT_EQ(h1, test::sdh().contentHash());
}

}  // namespace
