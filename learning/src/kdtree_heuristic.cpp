#include "tipgrasp/learning/kdtree_heuristic.hpp"

#include <nanoflann.hpp>
#include <sstream>

#include "tipgrasp/core/detail/matrix_columns.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/detail/binary_io.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace tipgrasp::learning {
namespace {

constexpr char kMagic[8] = {'T', 'G', 'K', 'D', 'T', 'R', '0', '1'};

using CodeColumns = tipgrasp::detail::MatrixColumns<Eigen::MatrixXd>;

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, CodeColumns>,
                                                 CodeColumns, -1, std::size_t>;

std::uint64_t cacheKey(const kinematics::HandModel& hand, const KdTreeHeuristicOptions& o) {
  std::uint64_t h = hand.contentHash();
  h = grasping::detail::fnv1a(&o.num_samples, sizeof(o.num_samples), h);
  h = grasping::detail::fnv1a(&o.seed, sizeof(o.seed), h);
  h = grasping::detail::fnv1a(&o.code_position_weight, sizeof(o.code_position_weight), h);
  return h;
}

}  // namespace

struct KdTreeHeuristic::Index {
  CodeColumns data;
  Tree tree;
  Index(const Eigen::MatrixXd& codes)
      : data{&codes},
        tree(static_cast<int>(codes.rows()), data, nanoflann::KDTreeSingleIndexAdaptorParams(12)) {
    tree.buildIndex();
  }
};

Json toJson(const KdTreeHeuristicOptions& o) {
  return Json{
      {"num_samples", o.num_samples}, {"seed", o.seed}, {"code_position_weight", o.code_position_weight}};
}

KdTreeHeuristic::~KdTreeHeuristic() = default;

void KdTreeHeuristic::buildIndex() {
  index_ = std::make_unique<Index>(codes_);
}

std::shared_ptr<const KdTreeHeuristic> KdTreeHeuristic::build(const kinematics::HandModel& hand,
                                                              const kinematics::SelfCollisionChecker& checker,
                                                              const KdTreeHeuristicOptions& options) {
  if (options.num_samples == 0)
    throw InvalidArgument(describeMismatch("KdTreeHeuristic num_samples", "at least 1", "0"));
  std::shared_ptr<KdTreeHeuristic> h(new KdTreeHeuristic());
  h->options_ = options;
  Rng rng(options.seed);
  const auto r = kinematics::sampleFreeConfigurations(hand, checker, options.num_samples, rng);
  if (r.samples.cols() == 0)
    throw ModelError(describeMismatch("C_free of " + hand.name(), "collision-free configurations",
                                      "none in " + std::to_string(r.attempts) + " draws"));
  h->configurations_ = r.samples;
  h->rejection_rate_ = r.rejectionRate();
  const int f = hand.numFingertips();
  h->codes_.resize(f * (f - 1), r.samples.cols());
  kinematics::HandData data(hand);
  for (Eigen::Index i = 0; i < r.samples.cols(); ++i)
    h->codes_.col(i) = computeGraspCode(kinematics::fingertipContacts(hand, r.samples.col(i), data),
                                        GraspCodeOptions{options.code_position_weight})
                           .values;
  h->buildIndex();
  return h;
}

std::shared_ptr<const KdTreeHeuristic> KdTreeHeuristic::loadOrBuild(
    const kinematics::HandModel& hand, const kinematics::SelfCollisionChecker& checker,
    const KdTreeHeuristicOptions& options, const std::filesystem::path& cache_dir, bool* loaded) {
  const std::uint64_t key = cacheKey(hand, options);
  std::ostringstream name;
  name << "kdtree-" << std::hex << key << ".bin";
  const auto file = cache_dir / name.str();
  {
    grasping::detail::BinaryReader r(file);
    char magic[8];
    std::uint64_t k = 0, rows_q = 0, rows_c = 0, cols = 0;
    if (r.getBytes(magic, 8) && std::memcmp(magic, kMagic, 8) == 0 && r.get(k) && k == key && r.get(rows_q) &&
        r.get(rows_c) && r.get(cols) && rows_q == static_cast<std::uint64_t>(hand.numActuated()) &&
        rows_c == static_cast<std::uint64_t>(hand.numFingertips() * (hand.numFingertips() - 1)) &&
        cols == options.num_samples) {
      std::shared_ptr<KdTreeHeuristic> h(new KdTreeHeuristic());
      h->options_ = options;
      h->configurations_.resize(static_cast<Eigen::Index>(rows_q), static_cast<Eigen::Index>(cols));
      h->codes_.resize(static_cast<Eigen::Index>(rows_c), static_cast<Eigen::Index>(cols));
      if (r.getBytes(h->configurations_.data(), sizeof(double) * rows_q * cols) &&
          r.getBytes(h->codes_.data(), sizeof(double) * rows_c * cols) && r.atEnd()) {
        h->buildIndex();
        if (loaded) *loaded = true;
        return h;
      }
    }
  }
  if (loaded) *loaded = false;
  auto h = build(hand, checker, options);
  grasping::detail::BinaryWriter w;
  w.putBytes(kMagic, 8);
  w.put(key);
  w.put(static_cast<std::uint64_t>(h->configurations_.rows()));
  w.put(static_cast<std::uint64_t>(h->codes_.rows()));
  w.put(static_cast<std::uint64_t>(h->codes_.cols()));
  w.putBytes(h->configurations_.data(), sizeof(double) * static_cast<std::size_t>(h->configurations_.size()));
  w.putBytes(h->codes_.data(), sizeof(double) * static_cast<std::size_t>(h->codes_.size()));
  w.commit(file);
  return h;
}

grasping::ReachabilityEstimate KdTreeHeuristic::evaluate(const GraspCode& code, double) const {
  if (static_cast<Eigen::Index>(code.size()) != codes_.rows())
    throw InvalidArgument(describeMismatch("KdTreeHeuristic::evaluate",
                                           "a code of " + std::to_string(codes_.rows()) + " entries",
                                           std::to_string(code.size())));
  std::size_t idx = 0;
  double d2 = 0;
  nanoflann::KNNResultSet<double, std::size_t> result(1);
  result.init(&idx, &d2);
  index_->tree.findNeighbors(result, code.values.data(), nanoflann::SearchParams());
  return grasping::ReachabilityEstimate{configurations_.col(static_cast<Eigen::Index>(idx)), -std::sqrt(d2)};
}

}  // namespace tipgrasp::learning
