#include "tipgrasp/learning/forest_heuristic.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "detail/parallel.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/learning/memory.hpp"

namespace tipgrasp::learning {
namespace {

constexpr std::size_t kBlock = 1024;

void checkConfigurations(const kinematics::HandModel& hand, const Eigen::MatrixXd& Q, const char* where) {
  if (Q.rows() != hand.numActuated())
    throw InvalidArgument(describeMismatch(
        where, std::to_string(hand.numActuated()) + " rows (the actuated joints of " + hand.name() + ")",
        std::to_string(Q.rows())));
  if (!Q.allFinite())
    throw InvalidArgument(describeMismatch(where, "finite configurations", "NaN or infinite entries"));
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  return v[i];
}

}  // namespace

Json toJson(const ForestHeuristicOptions& o) {
  return Json{{"forest", toJson(o.forest)},
              {"rstar_forest", toJson(o.rstar_forest)},
              {"code_normal_turn_copies", o.code_normal_turn_copies},
              {"code_normal_turn_rad", o.code_normal_turn},
              {"code_position_weight", o.code_position_weight},
              {"centroid_distance_weight", o.centroid_distance_weight},
              {"calibration_samples", o.calibration_samples},
              {"rstar_density_max_components", o.rstar_density_max_components},
              {"rstar_density_fit", toJson(o.rstar_density_fit)},
              {"coverage_quantile", o.coverage_quantile},
              {"coverage_holdout", o.coverage_holdout}};
}

Eigen::MatrixXd graspCodesOf(const kinematics::HandModel& hand, const Eigen::MatrixXd& Q, double weight,
                             double max_normal_turn, std::uint64_t seed) {
  const int f = hand.numFingertips();
  Eigen::MatrixXd C(f * (f - 1), Q.cols());
  const double cos_max = std::cos(max_normal_turn);
  detail::forEachBlock(
      static_cast<std::size_t>(Q.cols()), kBlock, [&](std::size_t block, std::size_t b, std::size_t e) {
        kinematics::HandData data(hand);
        Rng rng(seed + 0x9e3779b97f4a7c15ULL * (block + 1));  // one stream per block: any core count
        for (std::size_t i = b; i < e; ++i) {
          const auto c = static_cast<Eigen::Index>(i);
          auto tips = kinematics::fingertipContacts(hand, Q.col(c), data);
          if (max_normal_turn > 0)
            for (auto& t : tips) {  // turn by an angle uniform on the cap of half-angle max_normal_turn
              // Drawn z, y, x: the order GCC evaluated this constructor's three arguments in before the
              // order was fixed (random_geometry.hpp), so that the forests and plans recorded since stay.
              const double az = rng.normal(), ay = rng.normal(), ax = rng.normal();
              Eigen::Vector3d axis(ax, ay, az);
              axis -= axis.dot(t.n) * t.n;
              axis = axis.norm() > 1e-9 ? axis.normalized() : t.n.unitOrthogonal();
              t.n = Eigen::AngleAxisd(std::acos(rng.uniform(cos_max, 1.0)), axis) * t.n;
            }
          C.col(c) = computeGraspCode(tips, GraspCodeOptions{weight}).values;
        }
      });
  return C;
}

void ForestHeuristic::calibrate(const Eigen::MatrixXd& inputs, const ForestHeuristicOptions& o, Rng& rng) {
  const auto n = static_cast<std::size_t>(inputs.cols());
  const std::size_t k = std::min<std::size_t>(std::max<std::size_t>(o.calibration_samples, 1), n);
  std::vector<double> ell(k);
  std::vector<Eigen::Index> pick(k);
  for (std::size_t i = 0; i < k; ++i) pick[i] = static_cast<Eigen::Index>(k == n ? i : rng.uniformIndex(n));
  detail::forEachIndex(k, [&](std::size_t i) { ell[i] = logDensity(inputs.col(pick[i])).second; });
  reference_log_density_ = quantile(ell, 0.5);
  const double low = quantile(ell, o.coverage_quantile) - reference_log_density_;
  coverage_threshold_ = kind_ == Kind::R ? 1.0 / (1.0 + std::exp(-low)) : low;
}

std::shared_ptr<ForestHeuristic> ForestHeuristic::makeUntrained(Kind kind, const kinematics::HandModel& hand,
                                                                const ForestHeuristicOptions& o) {
  std::shared_ptr<ForestHeuristic> h(new ForestHeuristic());
  h->kind_ = kind;
  h->code_position_weight_ = o.code_position_weight;
  h->centroid_distance_weight_ = o.centroid_distance_weight;
  h->lower_ = hand.lowerLimits();
  h->upper_ = hand.upperLimits();
  h->hand_hash_ = hand.contentHash();
  return h;
}

std::shared_ptr<const ForestHeuristic> ForestHeuristic::trainR(const kinematics::HandModel& hand,
                                                               const Eigen::MatrixXd& manifold,
                                                               const ForestHeuristicOptions& o, Rng& rng) {
  checkConfigurations(hand, manifold, "ForestHeuristic::trainR manifold");
  auto h = makeUntrained(Kind::R, hand, o);
  if (o.code_normal_turn_copies < 0 ||
      !(o.code_normal_turn >= 0 && o.code_normal_turn < std::numbers::pi / 2))
    throw InvalidArgument(describeMismatch(
        "ForestHeuristicOptions code_normal_turn_copies, code_normal_turn",
        "copies >= 0 and an angle in [0, pi/2) rad",
        std::to_string(o.code_normal_turn_copies) + ", " + std::to_string(o.code_normal_turn)));
  // The exact codes first, then the copies with turned normals.
  const Eigen::Index n = manifold.cols();
  const int copies = o.code_normal_turn > 0 ? o.code_normal_turn_copies : 0;
  Eigen::MatrixXd X(hand.numFingertips() * (hand.numFingertips() - 1), n * (1 + copies));
  X.leftCols(n) = graspCodesOf(hand, manifold, o.code_position_weight);
  for (int c = 1; c <= copies; ++c)
    X.middleCols(c * n, n) =
        graspCodesOf(hand, manifold, o.code_position_weight, o.code_normal_turn, rng.nextSeed());
  h->forest_ = RegressionForest::train(X, manifold.replicate(1, 1 + copies), o.forest, rng);
  h->calibrate(X.leftCols(n), o, rng);  // on the samples' own codes
  return h;
}

std::shared_ptr<const ForestHeuristic> ForestHeuristic::trainRStar(const kinematics::HandModel& hand,
                                                                   const Eigen::MatrixXd& Q,
                                                                   const Eigen::VectorXd& r,
                                                                   const ForestHeuristicOptions& o,
                                                                   Rng& rng) {
  checkConfigurations(hand, Q, "ForestHeuristic::trainRStar experiences");
  return trainRStar(hand, Q, graspCodesOf(hand, Q, o.code_position_weight), r, o, rng);
}

std::shared_ptr<const ForestHeuristic> ForestHeuristic::trainRStar(
    const kinematics::HandModel& hand, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& C,
    const Eigen::VectorXd& r, const ForestHeuristicOptions& o, Rng& rng) {
  checkConfigurations(hand, Q, "ForestHeuristic::trainRStar experiences");
  const int f = hand.numFingertips();
  if (C.rows() != f * (f - 1) || C.cols() != Q.cols() || !C.allFinite())
    throw InvalidArgument(describeMismatch(
        "ForestHeuristic::trainRStar grasp codes",
        std::to_string(f * (f - 1)) + " x " + std::to_string(Q.cols()) + " finite entries",
        std::to_string(C.rows()) + " x " + std::to_string(C.cols()) + (C.allFinite() ? "" : ", not finite")));
  if (r.size() != Q.cols() || !r.allFinite() || (r.array() < 0).any())
    throw InvalidArgument(
        describeMismatch("ForestHeuristic::trainRStar centroid distances",
                         std::to_string(Q.cols()) + " finite distances >= 0 (m)",
                         std::to_string(r.size()) + " values" + (r.allFinite() ? "" : ", some not finite")));
  if (!(o.centroid_distance_weight > 0.0 && std::isfinite(o.centroid_distance_weight)))
    throw InvalidArgument(describeMismatch("ForestHeuristicOptions::centroid_distance_weight",
                                           "a finite weight > 0 (1/m)",
                                           std::to_string(o.centroid_distance_weight)));
  if (!(o.coverage_holdout >= 0.0 && o.coverage_holdout < 1.0))
    throw InvalidArgument(describeMismatch("ForestHeuristicOptions::coverage_holdout", "a share in [0, 1)",
                                           std::to_string(o.coverage_holdout)));
  // Held out only with enough on either side (else the in-sample threshold, as with share 0).
  const auto n = static_cast<std::size_t>(Q.cols());
  auto n_out = static_cast<std::size_t>(std::floor(o.coverage_holdout * static_cast<double>(n)));
  if (n_out < 20 || n - n_out < 2 * static_cast<std::size_t>(o.rstar_forest.min_samples_split)) n_out = 0;
  auto h = makeUntrained(Kind::RStar, hand, o);
  Eigen::MatrixXd X(C.rows() + 1, C.cols());
  X.topRows(C.rows()) = C;
  X.row(C.rows()) = o.centroid_distance_weight * r.transpose();
  h->forest_ = RegressionForest::train(X, Q, o.rstar_forest, rng);
  if (o.rstar_density_max_components > 0) {
    const int m = std::min<int>(o.rstar_density_max_components, static_cast<int>(X.cols()));
    h->density_ = selectGaussianMixtureByBic(X, m, o.rstar_density_fit, rng).best.model;
  }
  h->calibrate(X, o, rng);
  // The held-out threshold: a seeded split, the auxiliary R* on the rest, its scores on the held-out part
  // relative to its own training samples' median (drawn from rng after the model, so that the model is the
  // same for any share).
  if (n_out > 0) {
    std::vector<Eigen::Index> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<Eigen::Index>(i);
    for (std::size_t i = n - 1; i > 0; --i) std::swap(order[i], order[rng.uniformIndex(i + 1)]);
    const std::vector<Eigen::Index> held_out(order.begin(),
                                             order.begin() + static_cast<std::ptrdiff_t>(n_out)),
        rest(order.begin() + static_cast<std::ptrdiff_t>(n_out), order.end());
    auto aux_options = o;
    aux_options.coverage_holdout = 0.0;
    const auto aux = trainRStar(hand, Q(Eigen::all, rest), C(Eigen::all, rest), r(rest), aux_options, rng);
    std::vector<double> scores(n_out);
    detail::forEachIndex(n_out, [&](std::size_t i) {
      scores[i] = aux->logDensity(X.col(held_out[i])).second - aux->reference_log_density_;
    });
    h->coverage_threshold_ = quantile(scores, o.coverage_quantile);
  }
  return h;
}

std::shared_ptr<const ForestHeuristic> ForestHeuristic::trainRStar(const kinematics::HandModel& hand,
                                                                   const std::vector<Experience>& experiences,
                                                                   const ForestHeuristicOptions& o,
                                                                   Rng& rng) {
  const auto n = static_cast<Eigen::Index>(experiences.size());
  Eigen::MatrixXd Q(hand.numActuated(), n);
  Eigen::VectorXd r(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& e = experiences[static_cast<std::size_t>(i)];
    if (e.q.size() != Q.rows())
      throw InvalidArgument(describeMismatch("ForestHeuristic::trainRStar experience " + std::to_string(e.id),
                                             std::to_string(Q.rows()) + " joints",
                                             std::to_string(e.q.size())));
    Q.col(i) = e.q;
    r[i] = e.centroid_distance;
  }
  checkConfigurations(hand, Q, "ForestHeuristic::trainRStar experiences");
  const bool all_have_contacts = std::all_of(experiences.begin(), experiences.end(),
                                             [](const Experience& e) { return !e.contacts.empty(); });
  Eigen::MatrixXd C = all_have_contacts
                          ? Eigen::MatrixXd(hand.numFingertips() * (hand.numFingertips() - 1), n)
                          : graspCodesOf(hand, Q, o.code_position_weight);
  const GraspCodeOptions code_options{o.code_position_weight};
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& contacts = experiences[static_cast<std::size_t>(i)].contacts;
    if (contacts.empty()) continue;
    if (static_cast<int>(contacts.size()) != hand.numFingertips())
      throw InvalidArgument(describeMismatch("ForestHeuristic::trainRStar experience " +
                                                 std::to_string(experiences[static_cast<std::size_t>(i)].id),
                                             "none or " + std::to_string(hand.numFingertips()) + " contacts",
                                             std::to_string(contacts.size())));
    C.col(i) = computeGraspCode(contacts, code_options).values;
  }
  return trainRStar(hand, Q, C, r, o, rng);
}

grasping::ReachabilityEstimate ForestHeuristic::evaluate(const GraspCode& code, double r) const {
  const auto nc = static_cast<Eigen::Index>(code.size());
  const Eigen::Index want = forest_->inputDimension() - (kind_ == Kind::RStar ? 1 : 0);
  if (nc != want)
    throw InvalidArgument(describeMismatch(
        "ForestHeuristic::evaluate", "a code of " + std::to_string(want) + " entries", std::to_string(nc)));
  std::pair<Eigen::VectorXd, double> p;
  if (kind_ == Kind::RStar) {
    Eigen::VectorXd x(nc + 1);
    x.head(nc) = code.values;
    x[nc] = centroid_distance_weight_ * r;
    p = logDensity(x);
  } else {
    p = logDensity(code.values);
  }
  grasping::ReachabilityEstimate e;
  e.q = p.first.cwiseMax(lower_).cwiseMin(upper_);
  const double log_ratio = std::clamp(p.second - reference_log_density_, -700.0, 700.0);
  e.score = kind_ == Kind::R ? 1.0 / (1.0 + std::exp(-log_ratio)) : log_ratio;
  return e;
}

std::pair<Eigen::VectorXd, double> ForestHeuristic::logDensity(const Eigen::VectorXd& x) const {
  auto p = forest_->predict(x);
  return {std::move(p.mean), p.log_density + (density_ ? density_->logDensity(x) : 0.0)};
}

}  // namespace tipgrasp::learning
