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

// 02: the nanoflann index is stored after the samples, and the file's checksum is wordChecksum (01: samples
// only, the index rebuilt on load; fnv1a).
constexpr char kMagic[8] = {'T', 'G', 'K', 'D', 'T', 'R', '0', '2'};
constexpr std::size_t kLeafMaxSize = 12;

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
  // Built over `codes` (the constructor of nanoflann's index skips its own build: it would build twice).
  explicit Index(const Eigen::MatrixXd& codes)
      : data{&codes},
        tree(static_cast<int>(codes.rows()), data,
             nanoflann::KDTreeSingleIndexAdaptorParams(
                 kLeafMaxSize, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex)) {
    tree.buildIndex();
  }
  // Loaded from bytes saveIndex() wrote over the same codes; throws if they do not describe a sound index
  // over them (every leaf range and split dimension in bounds, every sample in exactly one place).
  Index(const Eigen::MatrixXd& codes, const std::string& bytes)
      : data{&codes},
        tree(static_cast<int>(codes.rows()), data,
             nanoflann::KDTreeSingleIndexAdaptorParams(
                 kLeafMaxSize, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex)) {
    std::istringstream in(bytes);
    tree.loadIndex(in);
    if (!in || in.peek() != std::char_traits<char>::eof() || !sound())
      throw std::runtime_error("a stored kd-tree index that does not match its samples");
  }
  std::string bytes() {
    std::ostringstream out;
    tree.saveIndex(out);
    return out.str();
  }

 private:
  bool sound() const {
    const auto n = static_cast<std::size_t>(data.m->cols());
    if (tree.m_size != n || tree.dim != static_cast<int>(data.m->rows()) || tree.vAcc.size() != n ||
        tree.root_node == nullptr)
      return false;
    std::vector<char> seen(n, 0);
    for (const auto i : tree.vAcc) {
      if (i >= n || seen[i]) return false;
      seen[i] = 1;
    }
    std::size_t covered = 0;
    std::vector<const Tree::Node*> stack{tree.root_node};
    while (!stack.empty()) {
      const auto* node = stack.back();
      stack.pop_back();
      if ((node->child1 == nullptr) != (node->child2 == nullptr)) return false;
      if (node->child1 == nullptr) {
        const auto& lr = node->node_type.lr;
        if (lr.left > lr.right || lr.right > n) return false;
        covered += lr.right - lr.left;
      } else {
        if (node->node_type.sub.divfeat < 0 || node->node_type.sub.divfeat >= tree.dim) return false;
        stack.push_back(node->child1);
        stack.push_back(node->child2);
      }
    }
    return covered == n;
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
    grasping::detail::BinaryReader r(file, grasping::detail::Checksum::Words);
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
      std::uint64_t index_size = 0;
      std::string index_bytes;
      if (r.getBytes(h->configurations_.data(), sizeof(double) * rows_q * cols) &&
          r.getBytes(h->codes_.data(), sizeof(double) * rows_c * cols) && r.get(index_size) &&
          index_size <= r.remaining()) {  // before allocating what the count says
        index_bytes.resize(index_size);
        if (r.getBytes(index_bytes.data(), index_size) && r.atEnd()) {
          try {
            h->index_ = std::make_unique<Index>(h->codes_, index_bytes);
            if (loaded) *loaded = true;
            return h;
          } catch (const std::runtime_error&) {  // rebuilt and rewritten below
          }
        }
      }
    }
  }
  if (loaded) *loaded = false;
  auto h = build(hand, checker, options);
  grasping::detail::BinaryWriter w(grasping::detail::Checksum::Words);
  w.putBytes(kMagic, 8);
  w.put(key);
  w.put(static_cast<std::uint64_t>(h->configurations_.rows()));
  w.put(static_cast<std::uint64_t>(h->codes_.rows()));
  w.put(static_cast<std::uint64_t>(h->codes_.cols()));
  w.putBytes(h->configurations_.data(), sizeof(double) * static_cast<std::size_t>(h->configurations_.size()));
  w.putBytes(h->codes_.data(), sizeof(double) * static_cast<std::size_t>(h->codes_.size()));
  const std::string index = h->index_->bytes();
  w.put(static_cast<std::uint64_t>(index.size()));
  w.putBytes(index.data(), index.size());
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
