// The cell file: the bundled default loads and puts its placement region and bin within the arm's reach; the
// frame algebra round-trips; bad values are refused naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "test_support.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/arm_inverse_kinematics.hpp"
#include "tipgrasp/kinematics/cell.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::kinematics;
using tipgrasp::test::expectThrowWith;

const std::filesystem::path kDataDir(TIPGRASP_DATA_DIR);

const Cell& defaultCell() {
  static const Cell cell = loadCell(defaultCellPath(kDataDir));
  return cell;
}

// The hand palm-down (its z along −z of W) with its root at p_W.
Pose palmDownAt(const Eigen::Vector3d& p_W, double yaw) {
  Pose X = Pose::Identity();
  X.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = p_W;
  return X;
}

TEST(Cell, DefaultCellPutsThePlacementRegionAndTheBinWithinReach) {
  const Cell& cell = defaultCell();
  ASSERT_TRUE(cell.arm);
  EXPECT_EQ(cell.arm->numJoints(), 6);
  EXPECT_TRUE(std::filesystem::exists(cell.hand_urdf));
  EXPECT_EQ(cell.fixedBoxes().size(), 1u + 5u + cell.obstacles.size());
  // Palm down 0.25 m above every corner of the placement region, at four yaws, and above the bin: reachable.
  for (double x : {cell.placement.x[0], cell.placement.x[1]})
    for (double y : {cell.placement.y[0], cell.placement.y[1]})
      for (double yaw : {0.0, 1.5, 3.0, -1.5}) {
        const ArmIkResult ik = inverseKinematics(*cell.arm, cell.X_BT(palmDownAt({x, y, 0.25}, yaw)));
        EXPECT_TRUE(ik.solved()) << x << " " << y << " yaw " << yaw << ": " << toString(ik.status);
      }
  const Eigen::Vector3d above_bin = cell.bin.X_WBin * Eigen::Vector3d(0, 0, cell.bin.size.z() + 0.2);
  EXPECT_TRUE(inverseKinematics(*cell.arm, cell.X_BT(palmDownAt(above_bin, 0.0))).solved());
  EXPECT_TRUE(cell.bin.contains(cell.bin.X_WBin * Eigen::Vector3d(0, 0, 0.05)));
  EXPECT_FALSE(cell.bin.contains(cell.bin.X_WBin * Eigen::Vector3d(0, 0, cell.bin.size.z() + 0.01)));
}

// X_WH(q) of every IK solution for X_BT(X_WH) is X_WH again (the mount and base compose as rigid transforms).
TEST(Cell, HandPoseThroughTheArmRoundTrips) {
  const Cell& cell = defaultCell();
  const Pose X_WH = palmDownAt({0.05, -0.1, 0.2}, 0.7);
  const ArmIkResult ik = inverseKinematics(*cell.arm, cell.X_BT(X_WH));
  ASSERT_TRUE(ik.solved());
  for (const auto& q : ik.solutions)
    EXPECT_LT((cell.X_WH(q).matrix() - X_WH.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  // The mount: 40 mm along tool0's z.
  EXPECT_LT((cell.X_TH.translation() - Eigen::Vector3d(0, 0, 0.04)).norm(), 1e-12);
}

TEST(Cell, BadValuesAreRefusedNamingTheField) {
  const Json good = readJsonFile(defaultCellPath(kDataDir), "cell");
  const std::filesystem::path dir = defaultCellPath(kDataDir).parent_path();
  auto load = [&](const std::function<void(Json&)>& edit) {
    Json j = good;
    edit(j);
    return cellFromJson(j, dir, "cell");
  };
  expectThrowWith<ModelError>([&] { load([](Json& j) { j["arm"]["X_WB"]["xyz"][0] = nullptr; }); },
                              {"cell.arm.X_WB.xyz", "numbers (m)"});
  expectThrowWith<ModelError>([&] { load([](Json& j) {
                                      j["camera"]["X_WC"]["rpy"] = {0, 1};
                                    }); },
                              {"cell.camera.X_WC.rpy", "3 numbers (rad)"});
  expectThrowWith<ModelError>([&] { load([](Json& j) {
                                      j["placement"]["x"] = {-0.2, 0.6};
                                    }); },
                              {"cell placement", "over the table", "0.6"});
  expectThrowWith<ModelError>([&] { load([](Json& j) { j["table"]["X_W"]["xyz"][2] = -0.3; }); },
                              {"cell table", "top is the plane z = 0", "-0.279"});
  expectThrowWith<ModelError>([&] { load([](Json& j) { j["hand"]["mount_link"] = "sdh_palm"; }); },
                              {"cell.hand.mount_link", "'sdh_palm', not a link of the arm"});
  expectThrowWith<ModelError>([&] { load([](Json& j) { j["hand"]["mount_link"] = "link_3"; }); },
                              {"cell.hand.mount_link", "before the last joint"});
  expectThrowWith<ModelError>([&] { load([](Json& j) { j["bin"]["size"][1] = 0.0; }); },
                              {"cell.bin.size", "> 0"});
  expectThrowWith<ModelError>([&] { load([](Json& j) {
                                      j["placement"]["y"] = {0.1, -0.1};
                                    }); },
                              {"cell.placement.y", "low <= high"});
  expectThrowWith<ModelError>([&] { load([](Json& j) { j.erase("table"); }); },
                              {"cell.table", "no such key"});
  expectThrowWith<ModelError>([&] { load([](Json& j) { j["format"] = "tipgrasp-recording"; }); },
                              {"a cell file", "tipgrasp-recording"});
  // Mount on flange (before tool0's rotation): the same hand pose as tool0 with the rotation folded in.
  const Cell flange = load([](Json& j) {
    j["hand"]["mount_link"] = "flange";
    j["hand"]["X_LH"] = {{"xyz", {0.04, 0, 0}}, {"rpy", {0, 1.5707963, 0}}};
  });
  EXPECT_LT((flange.X_TH.matrix() - defaultCell().X_TH.matrix()).cwiseAbs().maxCoeff(),
            1e-8);  // 1.5707963 is not π/2
}

}  // namespace
