#include "tipgrasp/learning/gaussian_mixture.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "detail/parallel.hpp"
#include "detail/whitening.hpp"
#include "tipgrasp/core/error.hpp"

namespace tipgrasp::learning {
namespace {

constexpr std::size_t kBlock = 2048;
const double kLog2Pi = std::log(2.0 * std::numbers::pi);

double logSumExp(const double* v, int n) {
  double mx = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) mx = std::max(mx, v[i]);
  if (!std::isfinite(mx)) return mx;
  double s = 0;
  for (int i = 0; i < n; ++i) s += std::exp(v[i] - mx);
  return mx + std::log(s);
}

void requireFinite(const Eigen::MatrixXd& X, const char* where) {
  if (!X.allFinite())
    throw InvalidArgument(describeMismatch(where, "finite samples", "NaN or infinite entries"));
}

}  // namespace

GaussianMixture::GaussianMixture(Eigen::VectorXd weights, std::vector<Eigen::VectorXd> means,
                                 std::vector<Eigen::MatrixXd> covariances)
    : weights_(std::move(weights)), means_(std::move(means)), covariances_(std::move(covariances)) {
  const auto m = static_cast<std::size_t>(weights_.size());
  if (m == 0 || means_.size() != m || covariances_.size() != m)
    throw InvalidArgument(describeMismatch("GaussianMixture",
                                           "equal numbers (>= 1) of weights, means, covariances",
                                           std::to_string(m) + ", " + std::to_string(means_.size()) + ", " +
                                               std::to_string(covariances_.size())));
  if ((weights_.array() < 0).any() || std::abs(weights_.sum() - 1.0) > 1e-9 || !weights_.allFinite())
    throw InvalidArgument(describeMismatch("GaussianMixture weights", "non-negative, summing to 1",
                                           "sum " + std::to_string(weights_.sum())));
  const auto d = means_[0].size();
  cholesky_.resize(m);
  cholesky_inverse_.resize(m);
  log_normalizer_.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    if (means_[k].size() != d || covariances_[k].rows() != d || covariances_[k].cols() != d ||
        !means_[k].allFinite() || !covariances_[k].allFinite())
      throw InvalidArgument(describeMismatch("GaussianMixture component " + std::to_string(k),
                                             "finite mean of size " + std::to_string(d) + " and " +
                                                 std::to_string(d) + "x" + std::to_string(d) + " covariance",
                                             "mean size " + std::to_string(means_[k].size()) +
                                                 ", covariance " + std::to_string(covariances_[k].rows()) +
                                                 "x" + std::to_string(covariances_[k].cols())));
    Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (covariances_[k] + covariances_[k].transpose()));
    if (llt.info() != Eigen::Success)
      throw InvalidArgument(describeMismatch("GaussianMixture component " + std::to_string(k),
                                             "a positive definite covariance",
                                             "a singular or indefinite one"));
    cholesky_[k] = llt.matrixL();
    cholesky_inverse_[k] = detail::lowerTriangularInverse(cholesky_[k]);
    log_normalizer_[k] = std::log(weights_[static_cast<Eigen::Index>(k)]) -
                         0.5 * static_cast<double>(d) * kLog2Pi - cholesky_[k].diagonal().array().log().sum();
  }
}

double GaussianMixture::logDensity(const Eigen::VectorXd& x) const {
  if (x.size() != dimension())
    throw InvalidArgument(describeMismatch("GaussianMixture::logDensity",
                                           "a point of dimension " + std::to_string(dimension()),
                                           "dimension " + std::to_string(x.size())));
  // One query at a time (R*'s experience density, per heuristic evaluation): per-thread scratch, so a query
  // allocates nothing.
  thread_local std::vector<double> lp, y;
  lp.resize(means_.size());
  if (x.size() == 7) {  // R*'s input (the SDH's code and r): a fixed-size product, which Eigen unrolls
    using M7 = Eigen::Matrix<double, 7, 7>;
    using V7 = Eigen::Matrix<double, 7, 1>;
    const V7 x7 = x;
    for (std::size_t k = 0; k < means_.size(); ++k) {
      const Eigen::Map<const M7> L_inv(cholesky_inverse_[k].data());  // zeros above the diagonal
      const V7 diff = x7 - means_[k];
      lp[k] = log_normalizer_[k] - 0.5 * L_inv.lazyProduct(diff).squaredNorm();
    }
    return logSumExp(lp.data(), static_cast<int>(lp.size()));
  }
  y.resize(static_cast<std::size_t>(x.size()));
  for (std::size_t k = 0; k < means_.size(); ++k) {
    const Eigen::VectorXd& mu = means_[k];
    lp[k] = log_normalizer_[k] -
            0.5 * detail::whitenedSquaredNorm(
                      cholesky_inverse_[k], [&](Eigen::Index i) { return x[i] - mu[i]; }, y.data());
  }
  return logSumExp(lp.data(), static_cast<int>(lp.size()));
}

double GaussianMixture::density(const Eigen::VectorXd& x) const {
  return std::exp(logDensity(x));
}

void GaussianMixture::componentLogDensities(const Eigen::MatrixXd& X, Eigen::Index begin, Eigen::Index n,
                                            Eigen::Ref<Eigen::MatrixXd> out) const {
  for (int k = 0; k < numComponents(); ++k) {
    Eigen::MatrixXd Y = X.middleCols(begin, n).colwise() - means_[k];
    cholesky_[k].triangularView<Eigen::Lower>().solveInPlace(Y);
    out.row(k) = (log_normalizer_[k] - 0.5 * Y.colwise().squaredNorm().array()).matrix();
  }
}

Eigen::VectorXd GaussianMixture::logDensities(const Eigen::MatrixXd& X) const {
  if (X.rows() != dimension())
    throw InvalidArgument(describeMismatch("GaussianMixture::logDensities",
                                           std::to_string(dimension()) + " rows", std::to_string(X.rows())));
  const auto N = static_cast<std::size_t>(X.cols());
  const int m = numComponents();
  Eigen::VectorXd out(X.cols());
  detail::forEachBlock(N, kBlock, [&](std::size_t, std::size_t b, std::size_t e) {
    const auto n = static_cast<Eigen::Index>(e - b);
    Eigen::MatrixXd lp(m, n);
    componentLogDensities(X, static_cast<Eigen::Index>(b), n, lp);
    for (Eigen::Index i = 0; i < n; ++i)
      out[static_cast<Eigen::Index>(b) + i] = logSumExp(lp.col(i).data(), m);
  });
  return out;
}

double GaussianMixture::overlapWithIsotropicGaussian(const Eigen::VectorXd& c, double variance) const {
  if (!(variance > 0) || c.size() != dimension())
    throw InvalidArgument(
        describeMismatch("GaussianMixture::overlapWithIsotropicGaussian",
                         "variance > 0 and a centre of dimension " + std::to_string(dimension()),
                         "variance " + std::to_string(variance) + ", dimension " + std::to_string(c.size())));
  const auto d = c.size();
  double sum = 0;
  for (std::size_t k = 0; k < means_.size(); ++k) {
    const Eigen::MatrixXd S = covariances_[k] + variance * Eigen::MatrixXd::Identity(d, d);
    const Eigen::LLT<Eigen::MatrixXd> llt(S);
    const Eigen::MatrixXd L = llt.matrixL();
    const Eigen::VectorXd y = L.triangularView<Eigen::Lower>().solve(c - means_[k]);
    const double log_n =
        -0.5 * static_cast<double>(d) * kLog2Pi - L.diagonal().array().log().sum() - 0.5 * y.squaredNorm();
    sum += weights_[static_cast<Eigen::Index>(k)] * std::exp(log_n);
  }
  return sum;
}

int GaussianMixture::numFreeParameters() const {
  const int m = numComponents(), d = dimension();
  return (m - 1) + m * d + m * d * (d + 1) / 2;
}

Json GaussianMixture::toJson() const {
  Json comps = Json::array();
  for (std::size_t k = 0; k < means_.size(); ++k) {
    std::vector<double> cov(covariances_[k].data(), covariances_[k].data() + covariances_[k].size());
    comps.push_back({{"weight", weights_[static_cast<Eigen::Index>(k)]},
                     {"mean", std::vector<double>(means_[k].data(), means_[k].data() + means_[k].size())},
                     {"covariance", cov}});
  }
  return Json{{"dimension", dimension()}, {"components", comps}};
}

GaussianMixture GaussianMixture::fromJson(const Json& j) {
  try {
    const int d = j.at("dimension").get<int>();
    Eigen::VectorXd w(static_cast<Eigen::Index>(j.at("components").size()));
    std::vector<Eigen::VectorXd> means;
    std::vector<Eigen::MatrixXd> covs;
    Eigen::Index k = 0;
    for (const auto& c : j.at("components")) {
      w[k++] = c.at("weight").get<double>();
      const auto mu = c.at("mean").get<std::vector<double>>();
      const auto cov = c.at("covariance").get<std::vector<double>>();
      if (d < 1 || mu.size() != static_cast<std::size_t>(d) ||
          cov.size() != static_cast<std::size_t>(d) * static_cast<std::size_t>(d))
        throw InvalidArgument(describeMismatch(
            "GaussianMixture JSON component",
            "mean of " + std::to_string(d) + " and covariance of " + std::to_string(d * d) + " numbers",
            std::to_string(mu.size()) + " and " + std::to_string(cov.size())));
      means.push_back(Eigen::Map<const Eigen::VectorXd>(mu.data(), d));
      covs.push_back(Eigen::Map<const Eigen::MatrixXd>(cov.data(), d, d));
    }
    return GaussianMixture(std::move(w), std::move(means), std::move(covs));
  } catch (const Json::exception& e) {
    throw InvalidArgument(describeMismatch("GaussianMixture JSON",
                                           "{dimension, components[{weight, mean, "
                                           "covariance}]}",
                                           e.what()));
  }
}

Json toJson(const GmmFitOptions& o) {
  return Json{{"max_iterations", o.max_iterations},
              {"tolerance", o.tolerance},
              {"covariance_regularization", o.covariance_regularization},
              {"restarts", o.restarts},
              {"kmeans_iterations", o.kmeans_iterations}};
}

namespace {

// k-means++ seeding then Lloyd iterations; returns the hard label of every sample.
std::vector<int> kmeansLabels(const Eigen::MatrixXd& X, int m, int iterations, Rng& rng) {
  const auto N = static_cast<std::size_t>(X.cols());
  Eigen::MatrixXd C(X.rows(), m);
  C.col(0) = X.col(static_cast<Eigen::Index>(rng.uniformIndex(N)));
  Eigen::VectorXd d2 = (X.colwise() - C.col(0)).colwise().squaredNorm().transpose();
  for (int k = 1; k < m; ++k) {
    const double total = d2.sum();
    Eigen::Index pick = 0;
    if (total > 0) {
      double u = rng.uniform01() * total;
      for (pick = 0; pick + 1 < X.cols(); ++pick) {
        u -= d2[pick];
        if (u < 0) break;
      }
    } else {
      pick = static_cast<Eigen::Index>(rng.uniformIndex(N));
    }
    C.col(k) = X.col(pick);
    d2 = d2.cwiseMin((X.colwise() - C.col(k)).colwise().squaredNorm().transpose());
  }
  std::vector<int> label(N, 0);
  const std::size_t blocks = detail::numBlocks(N, kBlock);
  for (int it = 0; it <= iterations; ++it) {
    detail::forEachBlock(N, kBlock, [&](std::size_t, std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        Eigen::Index best = 0;
        (C.colwise() - X.col(static_cast<Eigen::Index>(i))).colwise().squaredNorm().minCoeff(&best);
        label[i] = static_cast<int>(best);
      }
    });
    if (it == iterations) break;
    std::vector<Eigen::MatrixXd> sums(blocks, Eigen::MatrixXd::Zero(X.rows(), m));
    std::vector<Eigen::VectorXd> counts(blocks, Eigen::VectorXd::Zero(m));
    detail::forEachBlock(N, kBlock, [&](std::size_t blk, std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        sums[blk].col(label[i]) += X.col(static_cast<Eigen::Index>(i));
        counts[blk][label[i]] += 1;
      }
    });
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(X.rows(), m);
    Eigen::VectorXd n = Eigen::VectorXd::Zero(m);
    for (std::size_t blk = 0; blk < blocks; ++blk) {
      S += sums[blk];
      n += counts[blk];
    }
    for (int k = 0; k < m; ++k)
      if (n[k] > 0) C.col(k) = S.col(k) / n[k];  // an empty cluster keeps its centre
  }
  return label;
}

struct Components {
  Eigen::VectorXd weights;
  std::vector<Eigen::VectorXd> means;
  std::vector<Eigen::MatrixXd> covs;
};

// M-step from responsibilities R (m × N).
Components mStep(const Eigen::MatrixXd& X, const Eigen::MatrixXd& R, double reg) {
  const auto N = static_cast<std::size_t>(X.cols());
  const auto d = X.rows();
  const auto m = R.rows();
  const std::size_t blocks = detail::numBlocks(N, kBlock);
  std::vector<Eigen::MatrixXd> xs(blocks);
  std::vector<Eigen::VectorXd> ns(blocks);
  detail::forEachBlock(N, kBlock, [&](std::size_t blk, std::size_t b, std::size_t e) {
    const auto n = static_cast<Eigen::Index>(e - b), b0 = static_cast<Eigen::Index>(b);
    xs[blk] = X.middleCols(b0, n) * R.middleCols(b0, n).transpose();  // d × m
    ns[blk] = R.middleCols(b0, n).rowwise().sum();
  });
  Eigen::MatrixXd sx = Eigen::MatrixXd::Zero(d, m);
  Eigen::VectorXd nk = Eigen::VectorXd::Zero(m);
  for (std::size_t blk = 0; blk < blocks; ++blk) {
    sx += xs[blk];
    nk += ns[blk];
  }
  nk.array() +=
      10 * std::numeric_limits<double>::epsilon();  // as scikit-learn: no empty component divides by 0
  Components c;
  c.weights = nk / nk.sum();
  c.means.resize(static_cast<std::size_t>(m));
  for (Eigen::Index k = 0; k < m; ++k) c.means[static_cast<std::size_t>(k)] = sx.col(k) / nk[k];
  std::vector<std::vector<Eigen::MatrixXd>> cs(blocks);
  detail::forEachBlock(N, kBlock, [&](std::size_t blk, std::size_t b, std::size_t e) {
    const auto n = static_cast<Eigen::Index>(e - b), b0 = static_cast<Eigen::Index>(b);
    cs[blk].resize(static_cast<std::size_t>(m));
    for (Eigen::Index k = 0; k < m; ++k) {
      const Eigen::MatrixXd D = X.middleCols(b0, n).colwise() - c.means[static_cast<std::size_t>(k)];
      const Eigen::MatrixXd Dw = D.array().rowwise() * R.row(k).segment(b0, n).array();
      cs[blk][static_cast<std::size_t>(k)] = Dw * D.transpose();
    }
  });
  c.covs.assign(static_cast<std::size_t>(m), Eigen::MatrixXd::Zero(d, d));
  for (std::size_t blk = 0; blk < blocks; ++blk)
    for (Eigen::Index k = 0; k < m; ++k)
      c.covs[static_cast<std::size_t>(k)] += cs[blk][static_cast<std::size_t>(k)];
  for (Eigen::Index k = 0; k < m; ++k) {
    auto& S = c.covs[static_cast<std::size_t>(k)];
    S /= nk[k];
    S = 0.5 * (S + S.transpose());
    S.diagonal().array() += reg;
  }
  return c;
}

// E-step: responsibilities into R (m × N); returns Σ log p(x_n).
double eStep(const Eigen::MatrixXd& X, const GaussianMixture& g, Eigen::MatrixXd& R) {
  const auto N = static_cast<std::size_t>(X.cols());
  const int m = g.numComponents();
  std::vector<double> partial(detail::numBlocks(N, kBlock), 0.0);
  detail::forEachBlock(N, kBlock, [&](std::size_t blk, std::size_t b, std::size_t e) {
    const auto n = static_cast<Eigen::Index>(e - b), b0 = static_cast<Eigen::Index>(b);
    auto Rb = R.middleCols(b0, n);
    g.componentLogDensities(X, b0, n, Rb);
    double s = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double lse = logSumExp(Rb.col(i).data(), m);
      s += lse;
      Rb.col(i) = (Rb.col(i).array() - lse).exp().matrix();
    }
    partial[blk] = s;
  });
  double total = 0;
  for (double s : partial) total += s;
  return total;
}

}  // namespace

GmmFitResult fitGaussianMixture(const Eigen::MatrixXd& X, int m, const GmmFitOptions& o, Rng& rng) {
  requireFinite(X, "fitGaussianMixture data");
  if (m < 1 || X.cols() < m || X.rows() < 1)
    throw InvalidArgument(describeMismatch("fitGaussianMixture",
                                           "1 <= components <= samples and dimension >= 1",
                                           std::to_string(m) + " components, " + std::to_string(X.cols()) +
                                               " samples of dimension " + std::to_string(X.rows())));
  if (o.max_iterations < 1 || !(o.tolerance >= 0) || !(o.covariance_regularization >= 0) || o.restarts < 1 ||
      o.kmeans_iterations < 0)
    throw InvalidArgument(describeMismatch(
        "GmmFitOptions", "max_iterations >= 1, tolerance >= 0, regularization >= 0, restarts >= 1",
        toJson(o).dump()));
  const auto N = X.cols();
  GmmFitResult best;
  best.log_likelihood = -std::numeric_limits<double>::infinity();
  Eigen::MatrixXd R(m, N);
  for (int restart = 0; restart < o.restarts; ++restart) {
    const auto labels = kmeansLabels(X, m, o.kmeans_iterations, rng);
    R.setZero();
    for (Eigen::Index i = 0; i < N; ++i) R(labels[static_cast<std::size_t>(i)], i) = 1.0;
    auto c = mStep(X, R, o.covariance_regularization);
    GaussianMixture g(c.weights, c.means, c.covs);
    double prev = -std::numeric_limits<double>::infinity();
    GmmFitResult fit;
    for (int it = 1; it <= o.max_iterations; ++it) {
      const double ll = eStep(X, g, R);
      fit.iterations = it;
      fit.log_likelihood = ll;
      if (std::abs(ll - prev) / static_cast<double>(N) < o.tolerance) {
        fit.converged = true;
        break;
      }
      prev = ll;
      c = mStep(X, R, o.covariance_regularization);
      g = GaussianMixture(c.weights, c.means, c.covs);
    }
    // The reported likelihood is that of the returned model.
    if (!fit.converged) fit.log_likelihood = eStep(X, g, R);
    fit.model = std::move(g);
    if (fit.log_likelihood > best.log_likelihood) best = std::move(fit);
  }
  best.bic = -2.0 * best.log_likelihood + best.model.numFreeParameters() * std::log(static_cast<double>(N));
  return best;
}

GmmSelection selectGaussianMixtureByBic(const Eigen::MatrixXd& X, int max_components, const GmmFitOptions& o,
                                        Rng& rng) {
  if (max_components < 1)
    throw InvalidArgument(describeMismatch("selectGaussianMixtureByBic", "max_components >= 1",
                                           std::to_string(max_components)));
  GmmSelection sel;
  sel.best.bic = std::numeric_limits<double>::infinity();
  const int top = static_cast<int>(std::min<Eigen::Index>(max_components, X.cols()));
  for (int m = 1; m <= top; ++m) {
    auto fit = fitGaussianMixture(X, m, o, rng);
    sel.bic.push_back(fit.bic);
    if (fit.bic < sel.best.bic) sel.best = std::move(fit);
  }
  return sel;
}

}  // namespace tipgrasp::learning
