// The learned heuristics R and R* on the SDH: accuracy of Θ_γ against a trivial predictor, score calibration,
// r in R*'s input, serialization, and refusal of another hand's or corrupt blobs.
#include <gtest/gtest.h>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/learning/forest_heuristic.hpp"
#include "tipgrasp/learning/rstar_planner.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::learning;

struct Setup {
  kinematics::HandModel model =
      kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
  kinematics::SelfCollisionChecker checker{model};
  Eigen::MatrixXd manifold, held_out;
  std::shared_ptr<const ForestHeuristic> r;
  Setup() {
    Rng rng(21);
    manifold = kinematics::sampleFreeConfigurations(model, checker, 10000, rng).samples;
    held_out = kinematics::sampleFreeConfigurations(model, checker, 300, rng).samples;
    Rng train(22);
    r = ForestHeuristic::trainR(model, manifold, {}, train);
  }
};
const Setup& setup() {
  static const Setup s;
  return s;
}

double codeResidual(const kinematics::HandModel& hand, const Eigen::VectorXd& q, const GraspCode& code) {
  kinematics::HandData d(hand);
  return (computeGraspCode(kinematics::fingertipContacts(hand, q, d), GraspCodeOptions{10.0}).values -
          code.values)
      .norm();
}

}  // namespace

TEST(ForestHeuristic, ThetaGammaReproducesTheCodeFarBetterThanTheMeanConfiguration) {
  const auto& s = setup();
  const Eigen::VectorXd mean_q = s.manifold.rowwise().mean();
  const Eigen::MatrixXd codes = graspCodesOf(s.model, s.held_out, 10.0);
  double forest = 0, trivial = 0;
  for (Eigen::Index i = 0; i < s.held_out.cols(); ++i) {
    const GraspCode code{codes.col(i)};
    const auto est = s.r->evaluate(code);
    ASSERT_EQ(est.q.size(), s.model.numActuated());
    EXPECT_TRUE((est.q.array() >= s.model.lowerLimits().array()).all());
    EXPECT_TRUE((est.q.array() <= s.model.upperLimits().array()).all());
    forest += codeResidual(s.model, est.q, code);
    trivial += codeResidual(s.model, mean_q, code);
  }
  EXPECT_LT(forest, 0.5 * trivial) << "forest " << forest / codes.cols() << " trivial "
                                   << trivial / codes.cols();
}

TEST(ForestHeuristic, ScoreIsCalibratedOnTheManifoldAndLowForImpossibleCodes) {
  const auto& s = setup();
  const Eigen::MatrixXd codes = graspCodesOf(s.model, s.held_out, 10.0);
  std::vector<double> scores;
  for (Eigen::Index i = 0; i < codes.cols(); ++i)
    scores.push_back(s.r->evaluate(GraspCode{codes.col(i)}).score);
  std::sort(scores.begin(), scores.end());
  const double median = scores[scores.size() / 2];
  EXPECT_GT(median, 0.3);
  EXPECT_LT(median, 0.7);
  // Fingertips 40 cm apart: no SDH configuration reaches that (its span is ~25 cm).
  Eigen::VectorXd impossible = codes.col(0);
  impossible.head(3).setConstant(4.0);
  const double bad = s.r->evaluate(GraspCode{impossible}).score;
  EXPECT_LT(bad, s.r->coverageThreshold());
  EXPECT_LT(bad, 0.05);
}

TEST(ForestHeuristic, RStarUsesTheCentroidDistance) {
  const auto& s = setup();
  // Experiences: configurations with r correlated to the fingertip spread (as grasps of objects of a size).
  const Eigen::MatrixXd Q = s.manifold.leftCols(3000);
  const Eigen::MatrixXd codes = graspCodesOf(s.model, Q, 10.0);
  Eigen::VectorXd r(Q.cols());
  for (Eigen::Index i = 0; i < Q.cols(); ++i) r[i] = 0.01 + 0.05 * codes(0, i) / 10.0;
  Rng rng(3);
  const auto rstar = ForestHeuristic::trainRStar(s.model, Q, r, {}, rng);
  EXPECT_EQ(rstar->name(), "rstar");
  EXPECT_EQ(rstar->forest().inputDimension(), static_cast<int>(codes.rows()) + 1);
  double agree = 0, disagree = 0;
  for (Eigen::Index i = 0; i < 200; ++i) {
    agree += rstar->evaluate(GraspCode{codes.col(i)}, r[i]).score;
    disagree += rstar->evaluate(GraspCode{codes.col(i)}, r[i] + 0.5).score;
  }
  EXPECT_GT(agree, 3 * disagree);
  EXPECT_THROW(ForestHeuristic::trainRStar(s.model, Q, r.head(10), {}, rng), InvalidArgument);
}

TEST(ForestHeuristic, SerializeRoundTripAndRefusals) {
  const auto& s = setup();
  const auto bytes = s.r->serialize();
  const auto back = ForestHeuristic::deserialize(s.model, bytes);
  const Eigen::MatrixXd codes = graspCodesOf(s.model, s.held_out.leftCols(20), 10.0);
  for (Eigen::Index i = 0; i < codes.cols(); ++i) {
    const auto a = s.r->evaluate(GraspCode{codes.col(i)});
    const auto b = back->evaluate(GraspCode{codes.col(i)});
    EXPECT_EQ(a.q, b.q);
    EXPECT_EQ(a.score, b.score);
  }
  const auto other = kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_TEST_DATA_DIR) +
                                                         "/hands/four_finger/four_finger.urdf");
  try {
    ForestHeuristic::deserialize(other, bytes);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("another hand"), std::string::npos) << e.what();
  }
  auto corrupt = bytes;
  corrupt[corrupt.size() / 3] ^= 1;
  EXPECT_THROW(ForestHeuristic::deserialize(s.model, corrupt), InvalidArgument);
  Eigen::MatrixXd nan = s.manifold.leftCols(100);
  nan(2, 5) = std::nan("");
  Rng rng(1);
  EXPECT_THROW(ForestHeuristic::trainR(s.model, nan, {}, rng), InvalidArgument);
  EXPECT_THROW(ForestHeuristic::trainR(s.model, s.manifold.topRows(3), {}, rng), InvalidArgument);
  EXPECT_THROW(s.r->evaluate(GraspCode{Eigen::VectorXd::Zero(4)}), InvalidArgument);
}

TEST(RStarCoverage, SkipsAnObjectAfterRepeatedFallbacksAndRetries) {
  learning::RStarCoverage c(3, 5);
  const std::uint64_t a = 1, b = 2;
  for (int i = 0; i < 2; ++i) {
    EXPECT_FALSE(c.skip(a));
    c.record(a, true);
  }
  EXPECT_FALSE(c.skip(a));
  c.record(a, false);  // a success clears the record
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(c.skip(a));
    c.record(a, true);
  }
  int skipped = 0;
  for (int i = 0; i < 10; ++i) skipped += c.skip(a);
  EXPECT_EQ(skipped, 8);    // every 5th plan tries R* again
  EXPECT_FALSE(c.skip(b));  // other objects are unaffected
}
