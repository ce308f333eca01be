// The learned heuristics R and R* on the SDH: accuracy of Θ_γ against a trivial predictor, score calibration,
// r in R*'s input, serialization, and refusal of another hand's or corrupt blobs.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/detail/binary_io.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/learning/forest_heuristic.hpp"
#include "tipgrasp/learning/memory.hpp"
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

// Experiences for R*: the first n manifold configurations, their codes, and r correlated with the fingertip
// spread (as grasps of objects of a size).
struct Experiences {
  Eigen::MatrixXd Q, codes;
  Eigen::VectorXd r;
};
Experiences experiences(const Setup& s, Eigen::Index n) {
  Experiences e{s.manifold.leftCols(n), graspCodesOf(s.model, s.manifold.leftCols(n), 10.0),
                Eigen::VectorXd(n)};
  for (Eigen::Index i = 0; i < n; ++i) e.r[i] = 0.01 + 0.05 * e.codes(0, i) / 10.0;
  return e;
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

// Turned normals change only the normal terms ‖n_i − n_j‖, each by at most 2 · 2 sin(θ/2) (triangle
// inequality over the two turned normals); seeded.
TEST(ForestHeuristic, TurnedNormalCodesKeepDistancesAndBoundTheNormalTerms) {
  const auto& s = setup();
  const double turn = 0.35;
  const Eigen::MatrixXd exact = graspCodesOf(s.model, s.held_out, 10.0);
  const Eigen::MatrixXd turned = graspCodesOf(s.model, s.held_out, 10.0, turn, 7);
  EXPECT_EQ(turned, graspCodesOf(s.model, s.held_out, 10.0, turn, 7));
  EXPECT_NE(turned, graspCodesOf(s.model, s.held_out, 10.0, turn, 8));
  EXPECT_LT((turned.topRows(3) - exact.topRows(3)).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::ArrayXXd change = (turned.bottomRows(3) - exact.bottomRows(3)).cwiseAbs();
  EXPECT_LE(change.maxCoeff(), 4 * std::sin(turn / 2) + 1e-12);
  EXPECT_GT(change.mean(), 0.1 * std::sin(turn / 2));
}

// The planner asks R about surface contacts, whose normals the pads meet only within a tolerance. On a dense
// manifold (an evolved one: here 8000 configurations around one grasp, σ = 0.1 rad), R trained with turned
// copies of its codes places contacts with normals turned by up to 20° better than R trained on exact codes,
// measured as the fingertip distances its Θ_γ reproduces (the code's position terms, which turning leaves
// alone; measured 1.5 mm against 5.7 mm); on exact codes it stays close (1.4 against 1.3 mm).
TEST(ForestHeuristic, TurnedCodeCopiesPlaceContactsWithMisalignedNormals) {
  const auto& s = setup();
  const Eigen::VectorXd lo = s.model.lowerLimits(), hi = s.model.upperLimits();
  const Eigen::VectorXd q0 = lo + 0.6 * (hi - lo);
  Rng sample(31);
  auto around = [&](Eigen::Index n) {
    Eigen::MatrixXd Q(q0.size(), n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < q0.size(); ++j)
        Q(j, i) = std::clamp(q0[j] + 0.1 * sample.normal(), lo[j], hi[j]);
    return Q;
  };
  const Eigen::MatrixXd manifold = around(8000), held_out = around(300);
  ForestHeuristicOptions exact_only;
  exact_only.code_normal_turn_copies = 0;
  Rng a(22), b(22);
  const auto exact = ForestHeuristic::trainR(s.model, manifold, exact_only, a);
  const auto turned = ForestHeuristic::trainR(s.model, manifold, {}, b);
  const Eigen::MatrixXd exact_codes = graspCodesOf(s.model, held_out, 10.0);
  const Eigen::MatrixXd turned_codes =
      graspCodesOf(s.model, held_out, 10.0, 20.0 * std::numbers::pi / 180.0, 99);
  auto distanceError = [&](const ForestHeuristic& h, const Eigen::MatrixXd& codes) {
    double e = 0;
    kinematics::HandData d(s.model);
    for (Eigen::Index i = 0; i < codes.cols(); ++i) {
      const auto q = h.evaluate(GraspCode{codes.col(i)}).q;
      const auto reproduced =
          computeGraspCode(kinematics::fingertipContacts(s.model, q, d), GraspCodeOptions{10.0});
      e += (reproduced.values.head(3) - exact_codes.col(i).head(3)).norm() / 10.0;  // metres
    }
    return e / static_cast<double>(codes.cols());
  };
  const double exact_on_turned = distanceError(*exact, turned_codes);
  const double turned_on_turned = distanceError(*turned, turned_codes);
  const double exact_on_exact = distanceError(*exact, exact_codes);
  const double turned_on_exact = distanceError(*turned, exact_codes);
  EXPECT_LT(turned_on_turned, 0.5 * exact_on_turned) << turned_on_turned << " vs " << exact_on_turned;
  EXPECT_LT(turned_on_exact, 1.3 * exact_on_exact) << turned_on_exact << " vs " << exact_on_exact;
  for (const auto& [copies, turn] : {std::pair{-1, 0.3}, std::pair{3, -0.1}, std::pair{3, 2.0}}) {
    ForestHeuristicOptions bad;
    bad.code_normal_turn_copies = copies;
    bad.code_normal_turn = turn;
    Rng c(1);
    EXPECT_THROW(ForestHeuristic::trainR(s.model, manifold.leftCols(500), bad, c), InvalidArgument);
  }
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
  const auto [Q, codes, r] = experiences(s, 3000);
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
  for (const double w : {0.0, -1.0, std::nan("")}) {
    ForestHeuristicOptions o;
    o.centroid_distance_weight = w;
    EXPECT_THROW(ForestHeuristic::trainRStar(s.model, Q, r, o, rng), InvalidArgument) << w;
  }
}

// R*'s score is the joint log-density of (Θ_γ, x): the forest's log p(Θ_γ|x) plus the experience density's
// log p(x), relative to ℓ_ref. Checked against the two parts computed on their own, and against a model
// trained without the density (posterior alone).
TEST(ForestHeuristic, RStarScoreIsPosteriorPlusExperienceDensity) {
  const auto& s = setup();
  const auto [Q, codes, r] = experiences(s, 1500);
  Rng a(4), b(4);
  const auto with = ForestHeuristic::trainRStar(s.model, Q, r, {}, a);
  ForestHeuristicOptions none;
  none.rstar_density_max_components = 0;
  const auto without = ForestHeuristic::trainRStar(s.model, Q, r, none, b);
  ASSERT_NE(with->experienceDensity(), nullptr);
  EXPECT_EQ(without->experienceDensity(), nullptr);
  EXPECT_EQ(with->experienceDensity()->dimension(), static_cast<int>(codes.rows()) + 1);
  const Eigen::MatrixXd other = graspCodesOf(s.model, s.held_out.leftCols(50), 10.0);
  for (Eigen::Index i = 0; i < other.cols(); ++i) {
    const double ri = 0.02 + 0.001 * static_cast<double>(i);
    Eigen::VectorXd x(other.rows() + 1);
    x << other.col(i), ForestHeuristicOptions{}.centroid_distance_weight * ri;
    const double posterior = with->forest().predict(x).log_density;
    const double expected = std::clamp(
        posterior + with->experienceDensity()->logDensity(x) - with->referenceLogDensity(), -700.0, 700.0);
    EXPECT_NEAR(with->evaluate(GraspCode{other.col(i)}, ri).score, expected, 1e-9 * (1 + std::abs(expected)));
    const double alone =
        std::clamp(without->forest().predict(x).log_density - without->referenceLogDensity(), -700.0, 700.0);
    EXPECT_NEAR(without->evaluate(GraspCode{other.col(i)}, ri).score, alone, 1e-9 * (1 + std::abs(alone)));
  }
}

// Grasps of one kind (fingertips close together) and of another (far apart), from the manifold: `train`
// the closest 3000 but every 4th, `near` those held out (the experienced kind, not experienced), `far` the
// 1000 widest.
struct TwoKinds {
  Eigen::MatrixXd codes, Q;
  Eigen::VectorXd r;
  std::vector<Eigen::Index> near, far;
  double fractionCovered(const ForestHeuristic& h, bool of_near) const {
    int covered = 0;
    const auto& idx = of_near ? near : far;
    for (const auto i : idx)
      covered += h.evaluate(GraspCode{codes.col(i)}, 0.02).score >= h.coverageThreshold();
    return static_cast<double>(covered) / static_cast<double>(idx.size());
  }
};
TwoKinds twoKinds(const Setup& s) {
  TwoKinds k;
  k.codes = graspCodesOf(s.model, s.manifold, 10.0);
  std::vector<Eigen::Index> order(static_cast<std::size_t>(k.codes.cols()));
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<Eigen::Index>(i);
  std::sort(order.begin(), order.end(),
            [&](auto i, auto j) { return k.codes.col(i).head(3).sum() < k.codes.col(j).head(3).sum(); });
  std::vector<Eigen::Index> train;
  k.far.assign(order.end() - 1000, order.end());
  for (std::size_t j = 0; j < 4000; ++j) (j % 4 == 3 ? k.near : train).push_back(order[j]);
  k.Q.resize(s.model.numActuated(), static_cast<Eigen::Index>(train.size()));
  for (std::size_t j = 0; j < train.size(); ++j)
    k.Q.col(static_cast<Eigen::Index>(j)) = s.manifold.col(train[j]);
  k.r = Eigen::VectorXd::Constant(k.Q.cols(), 0.02);
  return k;
}

// What the density is for: grasps unlike every experience. A reachable grasp of the other kind must fall
// below the coverage threshold, held-out grasps of the experienced kind above it. The posterior alone
// separates them less.
TEST(ForestHeuristic, RStarCoverageSeparatesUnexperiencedGraspsWithTheDensity) {
  const auto& s = setup();
  const auto k = twoKinds(s);
  Rng a(5), b(5);
  const auto with = ForestHeuristic::trainRStar(s.model, k.Q, k.r, {}, a);
  ForestHeuristicOptions none;
  none.rstar_density_max_components = 0;
  const auto without = ForestHeuristic::trainRStar(s.model, k.Q, k.r, none, b);
  const double near_with = k.fractionCovered(*with, true), far_with = k.fractionCovered(*with, false);
  const double near_without = k.fractionCovered(*without, true),
               far_without = k.fractionCovered(*without, false);
  EXPECT_GT(near_with, 0.8) << near_with;  // measured 0.875 (posterior alone: 0.85 near, 0.17 far)
  EXPECT_LT(far_with, 0.05) << far_with;
  EXPECT_GT(near_with - far_with, near_without - far_without)
      << "with density " << near_with << "/" << far_with << ", without " << near_without << "/"
      << far_without;
}

// The held-out threshold is what its quantile says of new grasps of the experienced kind: with
// coverage_quantile 5%, about 95% of the held-out `near` grasps (never seen by either model) are covered;
// the in-sample threshold covers fewer of them (a training sample scores higher than a new one). The other
// kind stays uncovered. Sizes: 1000 near grasps, so the binomial sd at 95% is 0.7%; the bounds leave room
// for the auxiliary model's own 25% split.
TEST(ForestHeuristic, RStarHeldOutCoverageThresholdCoversItsQuantileOfNewGrasps) {
  const auto& s = setup();
  const auto k = twoKinds(s);
  ForestHeuristicOptions held_out;
  held_out.coverage_holdout = 0.25;
  Rng a(5), b(5);
  ForestHeuristicOptions in_sample_options;
  in_sample_options.coverage_holdout = 0.0;
  const auto in_sample = ForestHeuristic::trainRStar(s.model, k.Q, k.r, in_sample_options, a);
  const auto calibrated = ForestHeuristic::trainRStar(s.model, k.Q, k.r, held_out, b);
  const double near_in = k.fractionCovered(*in_sample, true), near_out = k.fractionCovered(*calibrated, true);
  EXPECT_GT(near_out, 0.9) << near_out;  // measured 0.964 (in-sample 0.875); thresholds -6.6 and -4.5
  EXPECT_LT(near_out, 0.99) << near_out;
  EXPECT_GT(near_out, near_in) << "held-out " << near_out << ", in-sample " << near_in;
  EXPECT_LT(calibrated->coverageThreshold(), in_sample->coverageThreshold());
  EXPECT_LT(k.fractionCovered(*calibrated, false), 0.1);
  // The model is the one trained without holding out (on all experiences, same seed): only the threshold
  // moved.
  EXPECT_EQ(calibrated->referenceLogDensity(), in_sample->referenceLogDensity());
  for (const auto i : {k.near[0], k.near[1], k.far[0]})
    EXPECT_EQ(calibrated->evaluate(GraspCode{k.codes.col(i)}, 0.02).score,
              in_sample->evaluate(GraspCode{k.codes.col(i)}, 0.02).score);
  // Bad shares, and too few experiences to hold out from.
  for (const double h : {-0.1, 1.0, std::nan("")}) {
    ForestHeuristicOptions bad;
    bad.coverage_holdout = h;
    Rng c(6);
    EXPECT_THROW(ForestHeuristic::trainRStar(s.model, k.Q, k.r, bad, c), InvalidArgument) << h;
  }
  // Too few experiences to hold out from (15 of 60): the in-sample threshold.
  Rng d(7), e(7);
  ForestHeuristicOptions in;
  in.coverage_holdout = 0.0;
  EXPECT_EQ(ForestHeuristic::trainRStar(s.model, k.Q.leftCols(60), k.r.head(60), held_out, d)->serialize(),
            ForestHeuristic::trainRStar(s.model, k.Q.leftCols(60), k.r.head(60), in, e)->serialize());
}

// R* learns the codes of its experiences' grasps C(γ), which carry the surface's normals, not the pads':
// here every contact normal is the pad's turned by 25° (about a random axis), as on an object whose surface
// the pads meet at an angle. Held-out grasps of the same kind, asked about with their contact normals, are
// covered when R* learned the contacts, and much less when it learned C(F(Θ)) (experiences without
// contacts). Training from experiences is the same as training from the matrices it assembles.
TEST(ForestHeuristic, RStarLearnsTheCodesOfItsExperiencesGrasps) {
  const auto& s = setup();
  const double turn = 25.0 * std::numbers::pi / 180.0;
  Rng axes(31);
  auto surfaceContacts = [&](const Eigen::VectorXd& q) {
    kinematics::HandData d(s.model);
    auto tips = kinematics::fingertipContacts(s.model, q, d);
    for (auto& t : tips) {
      Eigen::Vector3d axis(axes.normal(), axes.normal(), axes.normal());
      axis = (axis - axis.dot(t.n) * t.n).normalized();
      t.n = Eigen::AngleAxisd(turn, axis) * t.n;
    }
    return tips;
  };
  auto rOf = [](const std::vector<Contact>& c) { return 0.01 + 0.05 * (c[0].p - c[1].p).norm(); };
  // Experiences are one kind of grasp, as a training object's are: the configurations of the manifold whose
  // fingertip normals oppose most (largest sum of the two largest normal terms); every 5th held out.
  const Eigen::MatrixXd pads = graspCodesOf(s.model, s.manifold, 10.0);
  std::vector<Eigen::Index> order(static_cast<std::size_t>(pads.cols()));
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<Eigen::Index>(i);
  auto opposition = [&](Eigen::Index i) {
    Eigen::Vector3d n = pads.col(i).tail<3>();
    std::sort(n.data(), n.data() + 3);
    return n[1] + n[2];
  };
  std::sort(order.begin(), order.end(), [&](auto i, auto j) { return opposition(i) > opposition(j); });
  std::vector<Eigen::Index> train, held_out;
  for (std::size_t k = 0; k < 2000; ++k) (k % 5 == 4 ? held_out : train).push_back(order[k]);
  const auto n = static_cast<Eigen::Index>(train.size());
  std::vector<Experience> with_contacts, without_contacts;
  Eigen::MatrixXd Q(s.model.numActuated(), n), C(6, n);
  for (Eigen::Index i = 0; i < n; ++i) Q.col(i) = s.manifold.col(train[static_cast<std::size_t>(i)]);
  Eigen::VectorXd r(n);
  for (Eigen::Index i = 0; i < Q.cols(); ++i) {
    Experience e;
    e.id = i + 1;
    e.q = Q.col(i);
    e.contacts = surfaceContacts(e.q);
    e.centroid_distance = r[i] = rOf(e.contacts);
    C.col(i) = computeGraspCode(e.contacts, GraspCodeOptions{10.0}).values;
    with_contacts.push_back(e);
    e.contacts.clear();
    without_contacts.push_back(e);
  }
  {  // training from experiences is training from the matrices it assembles (the first 300, for speed)
    const std::vector<Experience> few_contacts(with_contacts.begin(), with_contacts.begin() + 300),
        few_pads(without_contacts.begin(), without_contacts.begin() + 300);
    Rng c(6), d(6), g(6), h(6);
    EXPECT_EQ(ForestHeuristic::trainRStar(s.model, few_contacts, {}, c)->serialize(),
              ForestHeuristic::trainRStar(s.model, Q.leftCols(300), C.leftCols(300), r.head(300), {}, d)
                  ->serialize());
    EXPECT_EQ(ForestHeuristic::trainRStar(s.model, few_pads, {}, g)->serialize(),
              ForestHeuristic::trainRStar(s.model, Q.leftCols(300), r.head(300), {}, h)->serialize());
  }
  Rng a(6), b(6);
  const auto learned_contacts = ForestHeuristic::trainRStar(s.model, with_contacts, {}, a);
  const auto learned_pads = ForestHeuristic::trainRStar(s.model, without_contacts, {}, b);
  auto fractionCovered = [&](const ForestHeuristic& h) {
    Rng again(32);
    std::swap(again, axes);  // the same held-out contacts for both models
    int covered = 0;
    for (const auto i : held_out) {
      const auto contacts = surfaceContacts(s.manifold.col(i));
      covered += h.evaluate(computeGraspCode(contacts, h.codeOptions()), rOf(contacts)).score >=
                 h.coverageThreshold();
    }
    std::swap(again, axes);
    return static_cast<double>(covered) / static_cast<double>(held_out.size());
  };
  const double with = fractionCovered(*learned_contacts), without = fractionCovered(*learned_pads);
  std::printf("held-out grasps covered: R* on contact codes %.3f, on C(F(theta)) %.3f\n", with, without);
  EXPECT_GT(with, 0.8) << with;               // measured 0.88
  EXPECT_LT(without, with - 0.3) << without;  // measured 0.47
  with_contacts[7].contacts.pop_back();
  Rng e(7);
  EXPECT_THROW(ForestHeuristic::trainRStar(s.model, with_contacts, {}, e), InvalidArgument);
}

// Memories saved before the experience density hold version-01 blobs (no density after the forest): they
// still load, and score with the posterior alone.
TEST(ForestHeuristic, LoadsVersion01BlobsWithoutDensity) {
  const auto& s = setup();
  const Eigen::MatrixXd Q = s.manifold.leftCols(600);
  const Eigen::VectorXd r = Eigen::VectorXd::Constant(Q.cols(), 0.02);
  ForestHeuristicOptions none;
  none.rstar_density_max_components = 0;
  Rng rng(6);
  const auto h = ForestHeuristic::trainRStar(s.model, Q, r, none, rng);
  grasping::detail::BinaryWriter w;  // the version-01 layout, written field by field
  const char magic[8] = {'T', 'G', 'H', 'E', 'U', 'R', '0', '1'};
  w.putBytes(magic, 8);
  w.put(h->handHash());
  w.put(std::int32_t{1});
  w.put(static_cast<std::int32_t>(s.model.numActuated()));
  w.putBytes(s.model.lowerLimits().data(), sizeof(double) * static_cast<std::size_t>(s.model.numActuated()));
  w.putBytes(s.model.upperLimits().data(), sizeof(double) * static_cast<std::size_t>(s.model.numActuated()));
  w.put(h->codeOptions().position_weight);
  w.put(ForestHeuristicOptions{}.centroid_distance_weight);  // the weight h was trained with
  w.put(h->referenceLogDensity());
  w.put(h->coverageThreshold());
  const auto f = h->forest().serialize();
  w.put(static_cast<std::uint64_t>(f.size()));
  w.putBytes(f.data(), f.size());
  const auto old = ForestHeuristic::deserialize(s.model, w.finish());
  EXPECT_EQ(old->experienceDensity(), nullptr);
  const Eigen::MatrixXd codes = graspCodesOf(s.model, s.held_out.leftCols(20), 10.0);
  for (Eigen::Index i = 0; i < codes.cols(); ++i)
    EXPECT_EQ(old->evaluate(GraspCode{codes.col(i)}, 0.03).score,
              h->evaluate(GraspCode{codes.col(i)}, 0.03).score);
}

// A blob's forest of 0 bytes (the model_blob fuzzer's long run: memcpy of nothing to an empty vector's null
// data(), undefined behaviour UBSan reports in the sanitizer build) and one stating more bytes than the blob
// holds (allocated before: up to 16 GB): both refused as a truncated forest, nothing allocated.
TEST(ForestHeuristic, AForestSizeThatIsZeroOrPastTheBlobsEndIsRefused) {
  const auto& s = setup();
  for (const std::uint64_t forest_bytes : {std::uint64_t{0}, std::uint64_t{1} << 33}) {
    grasping::detail::BinaryWriter w;  // the version-02 header, then the forest's size and nothing more
    const char magic[8] = {'T', 'G', 'H', 'E', 'U', 'R', '0', '2'};
    w.putBytes(magic, 8);
    w.put(s.r->handHash());
    w.put(std::int32_t{0});
    w.put(static_cast<std::int32_t>(s.model.numActuated()));
    w.putBytes(s.model.lowerLimits().data(),
               sizeof(double) * static_cast<std::size_t>(s.model.numActuated()));
    w.putBytes(s.model.upperLimits().data(),
               sizeof(double) * static_cast<std::size_t>(s.model.numActuated()));
    for (int k = 0; k < 4; ++k) w.put(0.5);  // the weights, the reference density, the threshold
    w.put(forest_bytes);
    try {
      ForestHeuristic::deserialize(s.model, w.finish());
      ADD_FAILURE() << "loaded a forest of " << forest_bytes << " bytes";
    } catch (const InvalidArgument& e) {
      const std::string why = e.what();
      EXPECT_NE(why.find(forest_bytes ? "a truncated forest" : "forest"), std::string::npos) << why;
    }
  }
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
  {  // R* with its experience density
    const Eigen::MatrixXd Q = s.manifold.leftCols(600);
    const Eigen::VectorXd r = Eigen::VectorXd::Constant(Q.cols(), 0.02);
    Rng rng(7);
    const auto h = ForestHeuristic::trainRStar(s.model, Q, r, {}, rng);
    ASSERT_NE(h->experienceDensity(), nullptr);
    const auto h2 = ForestHeuristic::deserialize(s.model, h->serialize());
    ASSERT_NE(h2->experienceDensity(), nullptr);
    for (Eigen::Index i = 0; i < codes.cols(); ++i)
      EXPECT_EQ(h->evaluate(GraspCode{codes.col(i)}, 0.025).score,
                h2->evaluate(GraspCode{codes.col(i)}, 0.025).score);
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

// The skip rule against its closed form: with k of n attempts covered, p ~ Beta(k + a, n − k + b) and a skip
// when p (t_R − t_s) <= (1 − p) t_f, i.e. p <= p* = t_f / (t_R − t_s + t_f). For integer parameters the Beta
// CDF is a binomial tail: I_x(α, β) = Σ_{j=α}^{α+β−1} C(α+β−1, j) x^j (1 − x)^{α+β−1−j}.
double betaCdfIntegers(double x, int alpha, int beta) {
  const int m = alpha + beta - 1;
  double sum = 0;
  for (int j = alpha; j <= m; ++j)
    sum += std::exp(std::lgamma(m + 1.0) - std::lgamma(j + 1.0) - std::lgamma(m - j + 1.0)) * std::pow(x, j) *
           std::pow(1 - x, m - j);
  return sum;
}

TEST(RStarCoverage, SkipsAsOftenAsThePosteriorSaysRStarWouldNotSaveTime) {
  learning::RStarCoverage c(3.0, 1.0);
  Rng rng(11);
  const std::uint64_t never = 1, sometimes = 2, unseen = 3, slow = 4, always = 5;
  // Never covered: 8 attempts of 10 ms, R takes 20 ms; no covering time (t_s = 0).
  for (int i = 0; i < 8; ++i) {
    c.recordAttempt(never, false, 0.010);
    c.recordR(never, 0.020);
  }
  // Covered 3 of 6: 5 ms when it covers, 15 ms when not; R 30 ms.
  for (int i = 0; i < 6; ++i) {
    c.recordAttempt(sometimes, i % 2 == 0, i % 2 == 0 ? 0.005 : 0.015);
    if (i % 2 == 1) c.recordR(sometimes, 0.030);
  }
  const int draws = 40000;
  int skipped_never = 0, skipped_sometimes = 0;
  for (int i = 0; i < draws; ++i) {
    skipped_never += c.skip(never, rng);
    skipped_sometimes += c.skip(sometimes, rng);
  }
  const double want_never = betaCdfIntegers(0.010 / (0.020 + 0.010), 3, 9);
  const double want_sometimes = betaCdfIntegers(0.015 / (0.030 - 0.005 + 0.015), 6, 4);
  const auto sd = [&](double q) { return std::sqrt(q * (1 - q) / draws); };
  EXPECT_NEAR(skipped_never / double(draws), want_never, 5 * sd(want_never));
  EXPECT_NEAR(skipped_sometimes / double(draws), want_sometimes, 5 * sd(want_sometimes));
  EXPECT_GT(want_never, 0.5);  // the cases differ: mostly skipped, mostly tried
  EXPECT_LT(want_sometimes, 0.3);
  EXPECT_NEAR(c.coverageProbability(never), 3.0 / 12.0, 1e-12);
  EXPECT_NEAR(c.coverageProbability(sometimes), 6.0 / 10.0, 1e-12);
  EXPECT_NEAR(c.coverageProbability(unseen), 3.0 / 4.0, 1e-12);
  // Never skipped: an unseen object, one R* has always covered; always: R* slower than R even when it covers.
  for (int i = 0; i < 3; ++i) c.recordAttempt(always, true, 0.004);
  c.recordAttempt(slow, true, 0.050);
  c.recordAttempt(slow, false, 0.010);
  c.recordR(slow, 0.020);
  int skipped_unseen = 0, skipped_always = 0, skipped_slow = 0;
  for (int i = 0; i < 1000; ++i) {
    skipped_unseen += c.skip(unseen, rng);
    skipped_always += c.skip(always, rng);
    skipped_slow += c.skip(slow, rng);
  }
  EXPECT_EQ(skipped_unseen, 0);
  EXPECT_EQ(skipped_always, 0);
  EXPECT_EQ(skipped_slow, 1000);
  EXPECT_THROW(learning::RStarCoverage(0.0, 1.0), InvalidArgument);
  EXPECT_THROW(learning::RStarCoverage(1.0, std::nan("")), InvalidArgument);
}
