// Growing one tree of the regression forest (RegressionForest::train): the split search over a node's
// samples and the leaves' Bayesian linear fits.
#include "detail/forest_training.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "detail/whitening.hpp"

namespace tipgrasp::learning::detail {

// The leaf's terms derived from its L (made or loaded): log det L, L⁻¹ and tr Σ.
void deriveFromCholesky(RegressionForest::Leaf& leaf) {
  leaf.log_det_L = leaf.L.diagonal().array().log().sum();
  leaf.L_inv = detail::lowerTriangularInverse(leaf.L);
  leaf.trace_sigma = leaf.L.squaredNorm();
}

namespace {

// Sufficient statistics of a sample set: M = Σ z zᵀ, z = [x; 1; y] (P = D + 1 + d).
struct Shapes {
  int D, d;
  int P() const { return D + 1 + d; }
};

// Residual scatter Σ (y − Wφ)(y − Wφ)ᵀ of the ridge fit W = B A⁻¹ (A = A0 + λI), and W, A⁻¹.
struct LinearFit {
  Eigen::MatrixXd W, A_inv, scatter;
  double n = 0;
};

LinearFit fitLinear(const Eigen::MatrixXd& M, const Shapes& s, double lambda) {
  const int q = s.D + 1;
  LinearFit f;
  const Eigen::MatrixXd A0 = M.topLeftCorner(q, q);
  const Eigen::MatrixXd B = M.bottomLeftCorner(s.d, q);
  const Eigen::MatrixXd C = M.bottomRightCorner(s.d, s.d);
  f.n = M(s.D, s.D);
  Eigen::MatrixXd A = A0;
  A.diagonal().array() += lambda;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
  f.A_inv = ldlt.solve(Eigen::MatrixXd::Identity(q, q));
  f.W = B * f.A_inv;
  f.scatter = C - f.W * B.transpose() - B * f.W.transpose() + f.W * A0 * f.W.transpose();
  f.scatter = 0.5 * (f.scatter + f.scatter.transpose());
  return f;
}

// The split search's node entropy, from the packed lower triangle of M (T = P(P+1)/2 entries, row by row):
// ½ log det of (C − B A⁻¹ Bᵀ)/n + floor·I, A = A0 + λI. That matrix is the ridge fit's residual covariance
// plus λ W Wᵀ/n (its penalty, ~λ/n of it: 1e-4 of a unit weight per sample), and it is the Schur complement
// in one Cholesky of the whole P × P matrix (λ added on A's diagonal, n·floor on C's): ½ log det is the sum
// of the log-diagonal of the factor's last d rows less (d/2) log n. One factorization of the P × P matrix
// instead of fitLinear's solves. +inf if degenerate.
template <int kP>
double packedEntropyOf(const double* packed, const Shapes& s, double lambda, double floor) {
  const int P = kP > 0 ? kP : s.P(), q = s.D + 1;
  const double n = packed[s.D * (s.D + 1) / 2 + s.D];  // M(D, D): the sample count
  if (n < 1) return std::numeric_limits<double>::infinity();
  constexpr int kSize = kP > 0 ? kP : Eigen::Dynamic;
  Eigen::Matrix<double, kSize, kSize> M(P, P);
  for (int r = 0, t = 0; r < P; ++r)
    for (int c = 0; c <= r; ++c) M(r, c) = packed[t++];
  for (int i = 0; i < q; ++i) M(i, i) += lambda;
  for (int i = q; i < P; ++i) M(i, i) += n * floor;
  const Eigen::LLT<decltype(M), Eigen::Lower> llt(M);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  double h = 0.0;
  for (int i = q; i < P; ++i) h += std::log(llt.matrixLLT()(i, i));
  return h - 0.5 * s.d * std::log(n);
}

double packedEntropy(const double* packed, const Shapes& s, double lambda, double floor) {
  if (s.P() == 14) return packedEntropyOf<14>(packed, s, lambda, floor);
  if (s.P() == 15) return packedEntropyOf<15>(packed, s, lambda, floor);
  return packedEntropyOf<0>(packed, s, lambda, floor);
}

// The bins a node's split search reads (see TreeBuilder::binStatistics): P = D + 1 + d rows of the sample
// matrix, nb bins per candidate feature, and per feature its input dimension and sorted thresholds.
struct BinLayout {
  int P, nb, nf;
  const int* features;
  const double* const* thresholds;
  const int* threshold_counts;
};

// For every sample (a column of Z, P rows): its z zᵀ's lower triangle packed into `outer`, added to the bin
// it falls in for each feature (bin = number of thresholds ≤ x) in `sums` (nf · nb · T), and counted in
// `counts`. Raw arrays and no Eigen, so that it can be compiled for AVX2 beside the baseline x86-64 build
// (whose Eigen alignment every other function keeps) and chosen at run time on CPUs that have it.
__attribute__((target_clones("avx2", "default"))) void accumulateBins(const double* Z, const int* samples,
                                                                      std::size_t count, const BinLayout& l,
                                                                      double* __restrict outer,
                                                                      double* __restrict sums,
                                                                      int* __restrict counts) {
  const int P = l.P, T = P * (P + 1) / 2;
  for (std::size_t s = 0; s < count; ++s) {
    const double* z = Z + static_cast<std::ptrdiff_t>(samples[s]) * P;
    if (s + 8 < count) {  // the samples are scattered over Z: fetch ahead
      const double* ahead = Z + static_cast<std::ptrdiff_t>(samples[s + 8]) * P;
      __builtin_prefetch(ahead);
      __builtin_prefetch(ahead + P - 1);
    }
    for (int r = 0, t = 0; r < P; ++r)
      for (int c = 0; c <= r; ++c) outer[t++] = z[r] * z[c];
    for (int k = 0; k < l.nf; ++k) {
      const double x = z[l.features[k]];
      const double* thr = l.thresholds[k];
      int bin = 0;  // counted without branches: the comparisons' outcomes are data, not a pattern
      for (int j = 0; j < l.threshold_counts[k]; ++j) bin += thr[j] <= x ? 1 : 0;
      const std::size_t at =
          static_cast<std::size_t>(k) * static_cast<std::size_t>(l.nb) + static_cast<std::size_t>(bin);
      ++counts[at];
      double* __restrict sum = sums + at * static_cast<std::size_t>(T);
      for (int t = 0; t < T; ++t) sum[t] += outer[t];
    }
  }
}

class TreeBuilder {
 public:
  TreeBuilder(const Eigen::MatrixXd& Z, const Shapes& s, const RegressionForestOptions& o, Rng rng)
      : Z_(Z), s_(s), o_(o), rng_(std::move(rng)) {}

  RegressionForest::Tree build(std::vector<int> idx) {
    idx_ = std::move(idx);
    grow(0, static_cast<int>(idx_.size()), 0);
    return std::move(tree_);
  }

 private:
  Eigen::MatrixXd stats(int b, int e) const {
    Eigen::MatrixXd G(s_.P(), e - b);
    for (int i = b; i < e; ++i) G.col(i - b) = Z_.col(idx_[static_cast<std::size_t>(i)]);
    return G * G.transpose();
  }

  int makeLeaf(int b, int e) {
    const Eigen::MatrixXd M = stats(b, e);
    const LinearFit f = fitLinear(M, s_, o_.prior_precision);
    RegressionForest::Leaf leaf;
    leaf.W = f.W;
    leaf.A_inv = f.A_inv;
    Eigen::MatrixXd S = f.scatter / std::max(1.0, f.n);
    S.diagonal().array() += o_.noise_floor;
    Eigen::LLT<Eigen::MatrixXd> llt(S);
    for (double extra = o_.noise_floor; llt.info() != Eigen::Success; extra *= 10) {
      S.diagonal().array() += extra;
      llt.compute(S);
    }
    leaf.L = llt.matrixL();
    deriveFromCholesky(leaf);
    leaf.num_samples = e - b;
    tree_.leaves.push_back(std::move(leaf));
    RegressionForest::Node node;
    node.leaf = static_cast<int>(tree_.leaves.size()) - 1;
    tree_.nodes.push_back(node);
    return static_cast<int>(tree_.nodes.size()) - 1;
  }

  // The features a node tries (a partial Fisher–Yates of all input dimensions) and, per feature, its sorted
  // distinct thresholds drawn from the node's samples, in the generator's order.
  void drawCandidates(int b, int n) {
    features_.resize(static_cast<std::size_t>(s_.D));
    for (int k = 0; k < s_.D; ++k) features_[static_cast<std::size_t>(k)] = k;
    const int nf = o_.features_per_split > 0 ? std::min(o_.features_per_split, s_.D) : s_.D;
    for (int k = 0; k < nf; ++k)
      std::swap(
          features_[static_cast<std::size_t>(k)],
          features_[static_cast<std::size_t>(k) + rng_.uniformIndex(static_cast<std::uint64_t>(s_.D - k))]);
    features_.resize(static_cast<std::size_t>(nf));
    thresholds_.resize(static_cast<std::size_t>(nf));
    for (int k = 0; k < nf; ++k) {
      auto& thr = thresholds_[static_cast<std::size_t>(k)];
      thr.clear();
      const int f = features_[static_cast<std::size_t>(k)];
      for (int t = 0; t < o_.thresholds_per_feature; ++t)
        thr.push_back(
            Z_(f, idx_[static_cast<std::size_t>(b) + rng_.uniformIndex(static_cast<std::uint64_t>(n))]));
      std::sort(thr.begin(), thr.end());
      thr.erase(std::unique(thr.begin(), thr.end()), thr.end());
    }
  }

  // One pass over the node's samples: each sample's z zᵀ (its lower triangle, packed) is added to the bin it
  // falls in for every candidate feature (bin = number of thresholds ≤ x), and counted there. The bins'
  // sums are then all a split needs: the samples left of threshold t are bins 0..t. P = D + 1 + d is fixed
  // at compile time for the SDH's forests (R: 14, R*: 15), so that the inner loops unroll and vectorize.
  void binStatistics() {
    const int P = s_.P(), T = P * (P + 1) / 2, nb = o_.thresholds_per_feature + 1;
    const std::size_t nf = features_.size();
    bin_sums_.assign(nf * static_cast<std::size_t>(nb * T), 0.0);
    bin_counts_.assign(nf * static_cast<std::size_t>(nb), 0);
    outer_.resize(static_cast<std::size_t>(T));
    threshold_ptrs_.clear();
    threshold_counts_.clear();
    for (const auto& thr : thresholds_) {
      threshold_ptrs_.push_back(thr.data());
      threshold_counts_.push_back(static_cast<int>(thr.size()));
    }
    const BinLayout layout{
        P, nb, static_cast<int>(nf), features_.data(), threshold_ptrs_.data(), threshold_counts_.data()};
    accumulateBins(Z_.data(), split_set_.data(), split_set_.size(), layout, outer_.data(), bin_sums_.data(),
                   bin_counts_.data());
  }

  // The samples a node chooses its split on: all of [b, e), or split_samples of them drawn with replacement.
  void drawSplitSet(int b, int n) {
    split_set_.clear();
    if (o_.split_samples > 0 && n > o_.split_samples) {
      for (int i = 0; i < o_.split_samples; ++i)
        split_set_.push_back(
            idx_[static_cast<std::size_t>(b) + rng_.uniformIndex(static_cast<std::uint64_t>(n))]);
    } else {
      split_set_.assign(idx_.begin() + b, idx_.begin() + b + n);
    }
  }

  int grow(int b, int e, int depth) {
    if (depth >= o_.max_depth || e - b < o_.min_samples_split || e - b < 2 * o_.min_samples_leaf)
      return makeLeaf(b, e);
    drawCandidates(b, e - b);
    drawSplitSet(b, e - b);
    binStatistics();
    const int n = static_cast<int>(split_set_.size());
    const int P = s_.P(), T = P * (P + 1) / 2, nb = o_.thresholds_per_feature + 1;
    // The node's own statistics: all bins of the first feature.
    std::vector<double> total(static_cast<std::size_t>(T), 0.0), left(static_cast<std::size_t>(T)),
        right(static_cast<std::size_t>(T));
    for (int j = 0; j < nb; ++j)
      for (int t = 0; t < T; ++t)
        total[static_cast<std::size_t>(t)] += bin_sums_[static_cast<std::size_t>(j * T + t)];
    const double h_parent = packedEntropy(total.data(), s_, o_.prior_precision, o_.noise_floor);
    double best_gain = 0;
    int best_feature = -1;
    double best_threshold = 0;
    for (std::size_t k = 0; k < features_.size(); ++k) {
      const auto& thr = thresholds_[k];
      std::fill(left.begin(), left.end(), 0.0);
      int n_left = 0;
      for (std::size_t t = 0; t < thr.size(); ++t) {  // threshold t: bins 0..t go left
        const std::size_t bin = k * static_cast<std::size_t>(nb) + t;
        const double* sum = bin_sums_.data() + bin * static_cast<std::size_t>(T);
        for (int u = 0; u < T; ++u) left[static_cast<std::size_t>(u)] += sum[u];
        n_left += bin_counts_[bin];
        const int n_right = n - n_left;
        if (n_left < o_.min_samples_leaf || n_right < o_.min_samples_leaf) continue;
        for (int u = 0; u < T; ++u)
          right[static_cast<std::size_t>(u)] =
              total[static_cast<std::size_t>(u)] - left[static_cast<std::size_t>(u)];
        const double hl = packedEntropy(left.data(), s_, o_.prior_precision, o_.noise_floor);
        const double hr = packedEntropy(right.data(), s_, o_.prior_precision, o_.noise_floor);
        const double gain = h_parent - (n_left * hl + n_right * hr) / n;
        if (std::isfinite(gain) && gain > best_gain) {
          best_gain = gain;
          best_feature = features_[k];
          best_threshold = thr[t];
        }
      }
    }
    if (best_feature < 0) return makeLeaf(b, e);
    const auto mid_it = std::partition(idx_.begin() + b, idx_.begin() + e,
                                       [&](int i) { return Z_(best_feature, i) < best_threshold; });
    const int mid = static_cast<int>(mid_it - idx_.begin());
    // A split chosen on a subset may leave fewer than min_samples_leaf of all samples on a side (rarely):
    // then no split.
    if (mid - b < o_.min_samples_leaf || e - mid < o_.min_samples_leaf) return makeLeaf(b, e);
    const int self = static_cast<int>(tree_.nodes.size());
    tree_.nodes.push_back({best_feature, best_threshold, -1, -1, -1});
    const int l = grow(b, mid, depth + 1);
    const int r = grow(mid, e, depth + 1);
    tree_.nodes[static_cast<std::size_t>(self)].left = l;
    tree_.nodes[static_cast<std::size_t>(self)].right = r;
    return self;
  }

  const Eigen::MatrixXd& Z_;
  Shapes s_;
  const RegressionForestOptions& o_;
  Rng rng_;
  std::vector<int> idx_;
  RegressionForest::Tree tree_;
  // A node's scratch (reused down the tree): candidate features and thresholds, per (feature, bin) the
  // packed sums of z zᵀ and the counts, one sample's packed z zᵀ.
  std::vector<int> features_, split_set_;
  std::vector<std::vector<double>> thresholds_;
  std::vector<double> bin_sums_, outer_;
  std::vector<int> bin_counts_;
  std::vector<const double*> threshold_ptrs_;
  std::vector<int> threshold_counts_;
};

}  // namespace

RegressionForest::Tree growTree(const Eigen::MatrixXd& Z, int D, int d,
                                const RegressionForestOptions& options, Rng rng, std::vector<int> idx) {
  return TreeBuilder(Z, Shapes{D, d}, options, std::move(rng)).build(std::move(idx));
}

}  // namespace tipgrasp::learning::detail
