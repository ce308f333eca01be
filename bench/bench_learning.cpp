// Learning figures (issue #4): one dreaming generation at N_i = 10^5 with its stages timed (GMM with BIC,
// Gaussian sampling, resampling, forest training; Arg 0 trains R on exact codes only, Arg 1 with the default
// turned-normal copies), GMM fits and forest training on the same data that
// bench/compare_sklearn.py fits with scikit-learn, and heuristic query times. Run:
//   build/release/bench/bench_learning [--benchmark_filter=...]
// env: NI (default 100000), MHAT (default 8), SKLEARN_DATA_DIR (default /tmp/tipgrasp-sklearn): where the
// data for compare_sklearn.py and our figures are written.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/learning/dreaming.hpp"
#include "tipgrasp/learning/forest_heuristic.hpp"
#include "tipgrasp/learning/gaussian_mixture.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::learning;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::size_t envSize(const char* name, std::size_t def) {
  const char* e = std::getenv(name);
  return e ? static_cast<std::size_t>(std::atoll(e)) : def;
}
std::filesystem::path dataDir() {
  const char* e = std::getenv("SKLEARN_DATA_DIR");
  return e ? e : "/tmp/tipgrasp-sklearn";
}

struct Setup {
  kinematics::HandModel hand =
      kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
  kinematics::SelfCollisionChecker checker{hand};
  Eigen::MatrixXd manifold;  // a bootstrap M_M
  Eigen::MatrixXd experiences;
  Setup() {
    Rng rng(1);
    manifold = kinematics::sampleFreeConfigurations(hand, checker, envSize("NI", 100000), rng).samples;
    // 40 experiences: configurations from the manifold's first columns (a stand-in for grasps).
    experiences = manifold.leftCols(40);
  }
};
Setup& setup() {
  static Setup s;
  return s;
}

void writeMatrix(const std::filesystem::path& file, const Eigen::MatrixXd& M) {
  // Raw little-endian float64, row-major N × d (numpy.fromfile(..).reshape(N, d)).
  std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  const Eigen::MatrixXd T = M.transpose();
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> R = T;
  out.write(reinterpret_cast<const char*>(R.data()), static_cast<std::streamsize>(sizeof(double) * R.size()));
}

void BM_DreamingGeneration(benchmark::State& state) {
  auto& s = setup();
  DreamingOptions o;
  o.manifold_samples = static_cast<std::size_t>(s.manifold.cols());
  o.max_components = static_cast<int>(envSize("MHAT", 8));
  for (auto _ : state) {
    Rng rng(2);
    const auto t0 = Clock::now();
    const auto boot = dream(s.hand, s.checker, Eigen::MatrixXd(), Eigen::MatrixXd(), o, rng);
    const double boot_s = since(t0);
    const auto t1 = Clock::now();
    const auto r = dream(s.hand, s.checker, boot.manifold, s.experiences, o, rng);
    const double dream_s = since(t1);
    const auto t2 = Clock::now();
    ForestHeuristicOptions fo;  // Arg 0: R on the exact codes only (before turned-normal copies)
    if (state.range(0) == 0) fo.code_normal_turn_copies = 0;
    const auto h = ForestHeuristic::trainR(s.hand, r.manifold, fo, rng);
    const double forest_s = since(t2);
    state.counters["bootstrap_s"] = boot_s;
    state.counters["gmm_bic_s"] = r.gmm_s;
    state.counters["sampling_s"] = r.sampling_s;
    state.counters["resampling_s"] = r.resampling_s;
    state.counters["forest_s"] = forest_s;
    state.counters["generation_s"] = dream_s + forest_s;
    state.counters["m"] = r.gmm.numComponents();
    state.counters["new_samples"] = static_cast<double>(r.new_samples);
    state.counters["leaves"] = static_cast<double>(h->forest().numLeaves());
  }
}
BENCHMARK(BM_DreamingGeneration)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kSecond);

// One GMM fit of m components on the bootstrap manifold; the data and our figures go to SKLEARN_DATA_DIR for
// compare_sklearn.py (same m, tol, max_iter, reg_covar, n_init = 1, k-means initialization).
void BM_GmmFit(benchmark::State& state) {
  auto& s = setup();
  const int m = static_cast<int>(state.range(0));
  writeMatrix(dataDir() / "manifold.f64", s.manifold);
  for (auto _ : state) {
    Rng rng(3);
    const auto t = Clock::now();
    const auto fit = fitGaussianMixture(s.manifold, m, {}, rng);
    const double secs = since(t);
    state.counters["mean_loglik"] = fit.log_likelihood / static_cast<double>(s.manifold.cols());
    state.counters["iterations"] = fit.iterations;
    state.counters["seconds"] = secs;
    std::ofstream(dataDir() / ("tipgrasp_gmm_m" + std::to_string(m) + ".json")) << Json{
        {"m", m},
        {"seconds", secs},
        {"mean_loglik", fit.log_likelihood / s.manifold.cols()},
        {"iterations", fit.iterations},
        {"n", s.manifold.cols()}}.dump();
  }
}
BENCHMARK(BM_GmmFit)->Arg(4)->Arg(8)->Iterations(1)->Unit(benchmark::kSecond);

// The forest on codes -> configurations: trained on 80% of the manifold, the configuration error (mean
// ‖Θ_γ − Θ‖, rad) on the other 20%, the same split written for scikit-learn's RandomForestRegressor (the
// figures of the last run, 16384, are what compare_sklearn.py reads: run the default alone for its).
void BM_ForestTraining(benchmark::State& state) {
  auto& s = setup();
  const Eigen::MatrixXd codes = graspCodesOf(s.hand, s.manifold, 10.0);
  const Eigen::Index n = s.manifold.cols(), ntr = n * 4 / 5;
  writeMatrix(dataDir() / "codes.f64", codes);
  for (auto _ : state) {
    Rng rng(4);
    const auto t = Clock::now();
    RegressionForestOptions o;
    o.split_samples = static_cast<int>(state.range(0));
    const auto f = RegressionForest::train(codes.leftCols(ntr), s.manifold.leftCols(ntr), o, rng);
    const double secs = since(t);
    double err = 0;
    for (Eigen::Index i = ntr; i < n; ++i) err += (f->predict(codes.col(i)).mean - s.manifold.col(i)).norm();
    err /= static_cast<double>(n - ntr);
    state.counters["train_s"] = secs;
    state.counters["config_error_rad"] = err;
    std::ofstream(dataDir() / "tipgrasp_forest.json")
        << Json{{"seconds", secs}, {"config_error_rad", err}, {"train", ntr}, {"test", n - ntr}}.dump();
  }
}
// Arg: split_samples (4096 the default; 0: every split chosen on all of a node's samples).
BENCHMARK(BM_ForestTraining)->Arg(4096)->Arg(0)->Arg(16384)->Iterations(1)->Unit(benchmark::kSecond);

void BM_HeuristicQuery(benchmark::State& state) {
  auto& s = setup();
  static const auto h = [&] {
    Rng rng(5);
    return ForestHeuristic::trainR(s.hand, s.manifold, {}, rng);
  }();
  const Eigen::MatrixXd codes = graspCodesOf(s.hand, s.manifold.leftCols(1000), 10.0);
  Eigen::Index i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(h->evaluate(GraspCode{codes.col(i)}));
    i = (i + 1) % codes.cols();
  }
}
BENCHMARK(BM_HeuristicQuery);

// R*'s query (the forest over (C, r) and the density of the experiences' inputs): 1200 configurations of the
// manifold stand in for experiences, r uniform in [2, 6] cm.
void BM_RStarQuery(benchmark::State& state) {
  auto& s = setup();
  const Eigen::MatrixXd Q = s.manifold.leftCols(1200);
  const Eigen::MatrixXd codes = graspCodesOf(s.hand, Q, 10.0);
  static const auto h = [&] {
    Rng rng(6);
    Eigen::VectorXd r(Q.cols());
    for (Eigen::Index i = 0; i < r.size(); ++i) r[i] = rng.uniform(0.02, 0.06);
    return ForestHeuristic::trainRStar(s.hand, Q, codes, r, {}, rng);
  }();
  Eigen::Index i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(h->evaluate(GraspCode{codes.col(i)}, 0.04));
    i = (i + 1) % codes.cols();
  }
}
BENCHMARK(BM_RStarQuery);

}  // namespace

BENCHMARK_MAIN();
