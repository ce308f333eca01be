// Forward kinematics of tipgrasp against Orocos KDL: kdl_parser builds its own tree from the same URDF, and
// the mimic relations are read by urdfdom directly, so nothing of tipgrasp's parsing is shared with the
// oracle.
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <map>
#include <string>

#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::kinematics;

void compareWithKdl(const std::string& urdf_path, int num_configurations, std::uint64_t seed) {
  const HandModel model = HandModel::fromUrdfFile(urdf_path);
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(urdf_path, tree));
  const auto urdf_model = urdf::parseURDFFile(urdf_path);
  ASSERT_TRUE(urdf_model);

  // Value of any named joint given the actuated values, via urdfdom's own mimic data.
  std::map<std::string, int> actuated_index;
  for (int k = 0; k < model.numActuated(); ++k)
    actuated_index[model.joints()[model.actuatedJoints()[k]].name] = k;
  auto joint_value = [&](const std::string& name, const Eigen::VectorXd& q) {
    double mult = 1.0, off = 0.0;
    std::string cur = name;
    for (int guard = 0; guard < 32; ++guard) {
      const auto it = actuated_index.find(cur);
      if (it != actuated_index.end()) return mult * q[it->second] + off;
      const auto j = urdf_model->getJoint(cur);
      if (!j || !j->mimic) break;
      off += mult * j->mimic->offset;
      mult *= j->mimic->multiplier;
      cur = j->mimic->joint_name;
    }
    ADD_FAILURE() << "joint " << name << " is neither actuated nor a mimic of one";
    return 0.0;
  };

  const std::string root = model.links()[0].name;
  std::vector<KDL::Chain> chains(model.numFingertips());
  for (int i = 0; i < model.numFingertips(); ++i)
    ASSERT_TRUE(tree.getChain(root, model.links()[model.fingertips()[i].link].name, chains[i]));

  Rng rng(seed);
  HandData data(model);
  double worst_p = 0.0, worst_n = 0.0;
  for (int s = 0; s < num_configurations; ++s) {
    const Eigen::VectorXd q = sampleUniformConfiguration(model, rng);
    const auto tips = fingertipContacts(model, q, data);
    for (int i = 0; i < model.numFingertips(); ++i) {
      const KDL::Chain& chain = chains[i];
      KDL::JntArray jq(chain.getNrOfJoints());
      unsigned k = 0;
      for (const auto& seg : chain.segments)
        if (seg.getJoint().getType() != KDL::Joint::None) jq(k++) = joint_value(seg.getJoint().getName(), q);
      KDL::ChainFkSolverPos_recursive solver(chain);
      KDL::Frame X;
      ASSERT_GE(solver.JntToCart(jq, X), 0);
      const auto& ft = model.fingertips()[i];
      const KDL::Vector p = X * KDL::Vector(ft.p_L.x(), ft.p_L.y(), ft.p_L.z());
      const KDL::Vector n = X.M * KDL::Vector(ft.n_L.x(), ft.n_L.y(), ft.n_L.z());
      for (int c = 0; c < 3; ++c) {
        worst_p = std::max(worst_p, std::abs(p(c) - tips[i].p[c]));
        worst_n = std::max(worst_n, std::abs(n(c) - tips[i].n[c]));
      }
    }
  }
  EXPECT_LT(worst_p, 1e-9) << "worst fingertip position difference to KDL, m";
  EXPECT_LT(worst_n, 1e-9) << "worst pad normal difference to KDL";
}

TEST(ForwardKinematicsVsKdl, SdhOn2000SeededConfigurations) {
  compareWithKdl(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf", 2000, 7);
}

TEST(ForwardKinematicsVsKdl, FourFingerTestHandWithMimicChainAndOffsets) {
  compareWithKdl(std::string(TIPGRASP_TEST_DATA_DIR) + "/hands/four_finger/four_finger.urdf", 1000, 11);
}

}  // namespace
