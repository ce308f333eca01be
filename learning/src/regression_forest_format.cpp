// RegressionForest's stored form (the memory's models, RegressionForest::save): serialize, deserialize, and
// the checks that refuse corrupt or forged bytes before they allocate or index anything.
#include <cstring>
#include <fstream>

#include "detail/forest_training.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/file_io.hpp"
#include "tipgrasp/grasping/detail/binary_io.hpp"
#include "tipgrasp/learning/regression_forest.hpp"

namespace tipgrasp::learning {
namespace {

using grasping::detail::BinaryReader;
using grasping::detail::BinaryWriter;
// 02 stores split_samples after the noise floor; 01 (forests trained before it existed, on all of a node's
// samples) is read with split_samples 0.
constexpr char kMagic[8] = {'T', 'G', 'R', 'F', 'O', 'R', '0', '2'};
constexpr char kMagic01[8] = {'T', 'G', 'R', 'F', 'O', 'R', '0', '1'};
// The largest input or output dimension a stored forest may have.
constexpr int kMaxDimension = 4096;

void putMatrix(BinaryWriter& w, const Eigen::MatrixXd& m) {
  const std::int32_t r = static_cast<std::int32_t>(m.rows()), c = static_cast<std::int32_t>(m.cols());
  w.put(r);
  w.put(c);
  w.putBytes(m.data(), sizeof(double) * static_cast<std::size_t>(m.size()));
}
// A stored matrix of the expected shape; false for another shape or fewer bytes than it needs (checked
// before allocating).
bool getMatrix(BinaryReader& rd, Eigen::MatrixXd& m, int rows, int cols) {
  std::int32_t r = 0, c = 0;
  if (!rd.get(r) || !rd.get(c) || r != rows || c != cols || r < 0 || c < 0) return false;
  if (static_cast<std::uint64_t>(r) * static_cast<std::uint64_t>(c) > rd.remaining() / sizeof(double))
    return false;
  m.resize(r, c);
  return rd.getBytes(m.data(), sizeof(double) * static_cast<std::size_t>(m.size()));
}

}  // namespace

std::vector<char> RegressionForest::serialize() const {
  BinaryWriter w;
  w.putBytes(kMagic, sizeof(kMagic));
  const std::int32_t header[] = {input_dim_,
                                 output_dim_,
                                 numTrees(),
                                 options_.max_depth,
                                 options_.min_samples_split,
                                 options_.min_samples_leaf,
                                 options_.features_per_split,
                                 options_.thresholds_per_feature,
                                 options_.bootstrap ? 1 : 0};
  w.putBytes(header, sizeof(header));
  w.put(options_.prior_precision);
  w.put(options_.noise_floor);
  w.put(static_cast<std::int32_t>(options_.split_samples));
  for (const auto& t : trees_) {
    w.put(static_cast<std::uint32_t>(t.nodes.size()));
    for (const auto& n : t.nodes) {
      w.put(static_cast<std::int32_t>(n.feature));
      w.put(n.threshold);
      w.put(static_cast<std::int32_t>(n.left));
      w.put(static_cast<std::int32_t>(n.right));
      w.put(static_cast<std::int32_t>(n.leaf));
    }
    w.put(static_cast<std::uint32_t>(t.leaves.size()));
    for (const auto& l : t.leaves) {
      putMatrix(w, l.W);
      putMatrix(w, l.A_inv);
      putMatrix(w, l.L);
      w.put(static_cast<std::int32_t>(l.num_samples));
    }
  }
  return w.finish();
}

std::shared_ptr<const RegressionForest> RegressionForest::deserialize(std::vector<char> bytes) {
  BinaryReader rd(std::move(bytes));
  auto fail = [](const std::string& what) {
    return InvalidArgument(
        describeMismatch("regression forest data",
                         "a tipgrasp regression forest (" + std::string(kMagic, sizeof(kMagic)) + ")", what));
  };
  if (!rd.ok()) throw fail("a checksum mismatch (corrupt or truncated)");
  char magic[sizeof(kMagic)];
  if (!rd.getBytes(magic, sizeof(magic)) ||
      (std::memcmp(magic, kMagic, sizeof(kMagic)) != 0 && std::memcmp(magic, kMagic01, sizeof(kMagic)) != 0))
    throw fail("another format");
  const bool v01 = std::memcmp(magic, kMagic01, sizeof(kMagic)) == 0;
  std::int32_t h[9];
  std::shared_ptr<RegressionForest> f(new RegressionForest());
  auto& o = f->options_;
  std::int32_t split_samples = 0;
  if (!rd.getBytes(h, sizeof(h)) || !rd.get(o.prior_precision) || !rd.get(o.noise_floor) ||
      (!v01 && !rd.get(split_samples)))
    throw fail("a short header");
  o.split_samples = split_samples;
  f->input_dim_ = h[0];
  f->output_dim_ = h[1];
  o.num_trees = h[2];
  o.max_depth = h[3];
  o.min_samples_split = h[4];
  o.min_samples_leaf = h[5];
  o.features_per_split = h[6];
  o.thresholds_per_feature = h[7];
  o.bootstrap = h[8] != 0;
  // Dimensions up to kMaxDimension (a leaf's matrices are d × (D + 1) and (D + 1)², checked against the
  // bytes left as they are read).
  if (f->input_dim_ < 1 || f->output_dim_ < 1 || f->input_dim_ > kMaxDimension ||
      f->output_dim_ > kMaxDimension || o.num_trees < 1 || o.num_trees > 100000)
    throw fail("a bad header");
  const int D = f->input_dim_, d = f->output_dim_;
  f->trees_.resize(static_cast<std::size_t>(o.num_trees));
  for (auto& t : f->trees_) {
    std::uint32_t nn = 0, nl = 0;
    // A node takes 24 bytes and a leaf at least 40 (three matrix shapes and a count): counts the bytes left
    // cannot hold are refused before anything is allocated.
    if (!rd.get(nn) || nn == 0) throw fail("a tree without nodes");
    if (nn > rd.remaining() / 24) throw fail("more nodes than bytes");
    t.nodes.resize(nn);
    for (auto& n : t.nodes) {
      std::int32_t a, l, r, leaf;
      if (!rd.get(a) || !rd.get(n.threshold) || !rd.get(l) || !rd.get(r) || !rd.get(leaf))
        throw fail("short nodes");
      n.feature = a;
      n.left = l;
      n.right = r;
      n.leaf = leaf;
    }
    if (!rd.get(nl)) throw fail("short leaves");
    if (nl > rd.remaining() / 40) throw fail("more leaves than bytes");
    t.leaves.resize(nl);
    for (auto& l : t.leaves) {
      std::int32_t ns = 0;
      if (!getMatrix(rd, l.W, d, D + 1) || !getMatrix(rd, l.A_inv, D + 1, D + 1) ||
          !getMatrix(rd, l.L, d, d) || !rd.get(ns))
        throw fail("leaves of the wrong shape");
      l.num_samples = ns;
      detail::deriveFromCholesky(l);
    }
    // Structure check: every reference in range, so prediction can never run off the arrays.
    // Children come after their parent (pre-order), so no cycle either.
    for (int i = 0; i < static_cast<int>(nn); ++i) {
      const auto& n = t.nodes[static_cast<std::size_t>(i)];
      const bool leaf_ok = n.feature < 0 && n.leaf >= 0 && n.leaf < static_cast<int>(nl);
      const bool split_ok = n.feature >= 0 && n.feature < D && n.left > i && n.right > i &&
                            n.left < static_cast<int>(nn) && n.right < static_cast<int>(nn);
      if (!leaf_ok && !split_ok) throw fail("a node referring outside its tree");
    }
  }
  if (!rd.atEnd()) throw fail("trailing bytes");
  return f;
}

void RegressionForest::save(const std::filesystem::path& file) const {
  const auto bytes = serialize();
  std::ofstream out(file, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw FileError(describeMismatch("RegressionForest::save", "a writable file", file.string()));
}

std::shared_ptr<const RegressionForest> RegressionForest::load(const std::filesystem::path& file) {
  const std::string bytes = readFileBytes(file, "regression forest");
  return deserialize(std::vector<char>(bytes.begin(), bytes.end()));
}

}  // namespace tipgrasp::learning
