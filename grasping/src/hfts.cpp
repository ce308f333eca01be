#include "tipgrasp/grasping/hfts.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <sstream>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/detail/binary_io.hpp"

namespace tipgrasp::grasping {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
constexpr char kMagic[8] = {'T', 'G', 'H', 'F', 'T', 'S', '0', '1'};

// k-means++ then Lloyd on X[idx]; returns a label in [0, k) per entry of idx, every label used.
std::vector<int> kmeans(const std::vector<Vec6>& X, const std::vector<int>& idx, int k, int iterations,
                        Rng& rng) {
  const int n = static_cast<int>(idx.size());
  std::vector<Vec6> centres;
  centres.reserve(static_cast<std::size_t>(k));
  centres.push_back(X[idx[rng.uniformIndex(static_cast<std::uint64_t>(n))]]);
  std::vector<double> d2(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  while (static_cast<int>(centres.size()) < k) {
    double total = 0;
    for (int i = 0; i < n; ++i) {
      d2[i] = std::min(d2[i], (X[idx[i]] - centres.back()).squaredNorm());
      total += d2[i];
    }
    int pick = 0;
    if (total > 0) {
      double r = rng.uniform01() * total;
      for (pick = 0; pick < n - 1 && r >= d2[pick]; ++pick) r -= d2[pick];
    } else {
      pick = static_cast<int>(rng.uniformIndex(static_cast<std::uint64_t>(n)));
    }
    centres.push_back(X[idx[pick]]);
  }
  std::vector<int> label(static_cast<std::size_t>(n), 0);
  for (int it = 0; it < iterations; ++it) {
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      int best = 0;
      double bd = std::numeric_limits<double>::infinity();
      for (int c = 0; c < k; ++c) {
        const double d = (X[idx[i]] - centres[c]).squaredNorm();
        if (d < bd) {
          bd = d;
          best = c;
        }
      }
      changed = changed || best != label[i];
      label[i] = best;
    }
    std::vector<Vec6> sum(static_cast<std::size_t>(k), Vec6::Zero());
    std::vector<int> count(static_cast<std::size_t>(k), 0);
    for (int i = 0; i < n; ++i) {
      sum[label[i]] += X[idx[i]];
      ++count[label[i]];
    }
    for (int c = 0; c < k; ++c) {
      if (count[c] > 0) {
        centres[c] = sum[c] / count[c];
        continue;
      }
      // Empty cluster: move its centre to the point farthest from its own centre.
      int far = 0;
      double fd = -1;
      for (int i = 0; i < n; ++i) {
        const double d = (X[idx[i]] - centres[label[i]]).squaredNorm();
        if (d > fd && count[label[i]] > 1) {
          fd = d;
          far = i;
        }
      }
      --count[label[far]];
      label[far] = c;
      count[c] = 1;
      centres[c] = X[idx[far]];
      changed = true;
    }
    if (!changed && it > 0) break;
  }
  return label;
}

}  // namespace

Json toJson(const HftsOptions& o) {
  return Json{{"branching", o.branching},
              {"first_level_factor", o.first_level_factor},
              {"position_weight", o.position_weight},
              {"levels", o.levels},
              {"kmeans_iterations", o.kmeans_iterations},
              {"seed", o.seed}};
}

std::uint64_t hftsKey(const ObjectModel& object, const HftsOptions& o) {
  std::uint64_t h = object.contentHash();
  h = detail::fnv1a(&o.branching, sizeof(o.branching), h);
  h = detail::fnv1a(&o.first_level_factor, sizeof(o.first_level_factor), h);
  h = detail::fnv1a(&o.position_weight, sizeof(o.position_weight), h);
  h = detail::fnv1a(&o.levels, sizeof(o.levels), h);
  h = detail::fnv1a(&o.kmeans_iterations, sizeof(o.kmeans_iterations), h);
  h = detail::fnv1a(&o.seed, sizeof(o.seed), h);
  return h;
}

std::filesystem::path defaultCacheDirectory() {
  if (const char* d = std::getenv("TIPGRASP_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return std::filesystem::path(d) / "tipgrasp";
  if (const char* d = std::getenv("HOME"); d && *d) return std::filesystem::path(d) / ".cache" / "tipgrasp";
  return std::filesystem::temp_directory_path() / "tipgrasp-cache";
}

std::vector<int> Hfts::level(int l) const {
  std::vector<int> out;
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    if (nodes_[i].level == l) out.push_back(static_cast<int>(i));
  return out;
}

Hfts Hfts::build(const ObjectModel& object, const HftsOptions& o) {
  const auto& P = object.surfacePoints();
  const auto& N = object.surfaceNormals();
  const int n = static_cast<int>(P.cols());
  if (o.branching < 2 || o.first_level_factor < 1 || !(o.position_weight > 0) || o.levels < 0 ||
      o.kmeans_iterations < 1)
    throw InvalidArgument(describeMismatch(
        "HFTS options", "branching >= 2, first_level_factor >= 1, position_weight > 0", toJson(o).dump()));
  const int top = o.branching * o.first_level_factor;
  if (n < top)
    throw InvalidArgument(describeMismatch("HFTS of '" + object.name() + "'",
                                           "at least " + std::to_string(top) + " surface points",
                                           std::to_string(n)));
  Hfts h;
  h.key_ = hftsKey(object, o);
  h.num_levels_ = o.levels > 0
                      ? o.levels
                      : std::max(1, static_cast<int>(std::floor(std::log(double(n) / o.first_level_factor) /
                                                                std::log(double(o.branching)))) -
                                        1);
  std::vector<Vec6> X(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) X[i] << o.position_weight * P.col(i), N.col(i);
  h.point_order_.resize(static_cast<std::size_t>(n));
  std::iota(h.point_order_.begin(), h.point_order_.end(), 0);
  HftsNode root;
  root.point_end = n;
  h.nodes_.push_back(root);
  Rng rng(o.seed);

  // Breadth-first, so each level's nodes are contiguous and siblings are adjacent.
  std::vector<int> frontier{0};
  for (int l = 0; l < h.num_levels_; ++l) {
    std::vector<int> next;
    for (int parent : frontier) {
      const int b = h.nodes_[parent].point_begin, e = h.nodes_[parent].point_end;
      std::vector<int> idx(h.point_order_.begin() + b, h.point_order_.begin() + e);
      const int k = std::min(l == 0 ? top : o.branching, e - b);
      const auto label = kmeans(X, idx, k, o.kmeans_iterations, rng);
      std::vector<int> order(idx.size());
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(), [&](int a, int c) { return label[a] < label[c]; });
      for (std::size_t i = 0; i < order.size(); ++i) h.point_order_[b + static_cast<int>(i)] = idx[order[i]];
      h.nodes_[parent].child_begin = static_cast<int>(h.nodes_.size());
      int start = b;
      for (std::size_t i = 0; i < order.size(); ++i) {
        const bool last = i + 1 == order.size() || label[order[i + 1]] != label[order[i]];
        if (!last) continue;
        HftsNode c;
        c.level = l;
        c.parent = parent;
        c.point_begin = start;
        c.point_end = b + static_cast<int>(i) + 1;
        Eigen::Vector3d ps = Eigen::Vector3d::Zero(), ns = Eigen::Vector3d::Zero();
        Vec6 mean = Vec6::Zero();
        for (int j = c.point_begin; j < c.point_end; ++j) {
          ps += P.col(h.point_order_[j]);
          ns += N.col(h.point_order_[j]);
          mean += X[h.point_order_[j]];
        }
        const double cnt = c.point_end - c.point_begin;
        c.p = ps / cnt;
        mean /= cnt;
        double best = std::numeric_limits<double>::infinity();
        for (int j = c.point_begin; j < c.point_end; ++j) {
          const double d = (X[h.point_order_[j]] - mean).squaredNorm();
          if (d < best) {
            best = d;
            c.medoid = h.point_order_[j];
          }
        }
        c.n = ns.norm() > 1e-9 ? Eigen::Vector3d(ns.normalized()) : Eigen::Vector3d(N.col(c.medoid));
        next.push_back(static_cast<int>(h.nodes_.size()));
        h.nodes_.push_back(c);
        start = c.point_end;
      }
      h.nodes_[parent].child_end = static_cast<int>(h.nodes_.size());
    }
    frontier.swap(next);
  }
  // Leaves keep an empty child range.
  for (int leaf : frontier) h.nodes_[leaf].child_begin = h.nodes_[leaf].child_end = 0;
  return h;
}

void Hfts::save(const std::filesystem::path& file) const {
  detail::BinaryWriter w;
  w.putBytes(kMagic, sizeof(kMagic));
  w.put(key_);
  w.put(static_cast<std::int32_t>(num_levels_));
  w.put(static_cast<std::uint64_t>(nodes_.size()));
  w.put(static_cast<std::uint64_t>(point_order_.size()));
  for (const auto& nd : nodes_) {
    const std::int32_t ints[8] = {nd.level,       nd.parent,    nd.child_begin, nd.child_end,
                                  nd.point_begin, nd.point_end, nd.medoid,      0};
    w.putBytes(ints, sizeof(ints));
    w.putBytes(nd.p.data(), 3 * sizeof(double));
    w.putBytes(nd.n.data(), 3 * sizeof(double));
  }
  w.putBytes(point_order_.data(), point_order_.size() * sizeof(int));
  w.commit(file);
}

std::optional<Hfts> Hfts::load(const std::filesystem::path& file, std::uint64_t expected_key) {
  detail::BinaryReader r(file);
  char magic[8];
  Hfts h;
  std::int32_t levels = 0;
  std::uint64_t num_nodes = 0, num_points = 0;
  if (!r.getBytes(magic, sizeof(magic)) || std::memcmp(magic, kMagic, sizeof(kMagic)) != 0)
    return std::nullopt;
  if (!r.get(h.key_) || h.key_ != expected_key || !r.get(levels) || !r.get(num_nodes) || !r.get(num_points))
    return std::nullopt;
  if (num_nodes > (1u << 24) || num_points > (1u << 26)) return std::nullopt;
  h.num_levels_ = levels;
  h.nodes_.resize(num_nodes);
  for (auto& nd : h.nodes_) {
    std::int32_t ints[8];
    if (!r.getBytes(ints, sizeof(ints)) || !r.getBytes(nd.p.data(), 3 * sizeof(double)) ||
        !r.getBytes(nd.n.data(), 3 * sizeof(double)))
      return std::nullopt;
    nd.level = ints[0];
    nd.parent = ints[1];
    nd.child_begin = ints[2];
    nd.child_end = ints[3];
    nd.point_begin = ints[4];
    nd.point_end = ints[5];
    nd.medoid = ints[6];
  }
  h.point_order_.resize(num_points);
  if (!r.getBytes(h.point_order_.data(), num_points * sizeof(int)) || !r.atEnd()) return std::nullopt;
  return h;
}

Hfts Hfts::loadOrBuild(const ObjectModel& object, const HftsOptions& options,
                       const std::filesystem::path& cache_dir, bool* loaded) {
  const std::uint64_t key = hftsKey(object, options);
  std::ostringstream name;
  name << "hfts-" << std::hex << key << ".bin";
  const auto file = cache_dir / name.str();
  if (auto h = load(file, key)) {
    if (loaded) *loaded = true;
    return std::move(*h);
  }
  if (loaded) *loaded = false;
  Hfts h = build(object, options);
  h.save(file);
  return h;
}

}  // namespace tipgrasp::grasping
