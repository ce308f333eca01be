// `tipgrasp evolve`'s report: the CSVs and plots written from a memory (generations, evaluations, the PCA
// of the manifold), and the comparison of several runs' |S_n| (Fig. 6).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "detail/evolve_format.hpp"
#include "tipgrasp/apps/evolve_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/plots.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/learning/memory.hpp"

namespace tipgrasp::apps {

using detail::extraMean;
using detail::fmt;

namespace {

using Generations = std::vector<learning::GenerationRecord>;
using Evaluations = std::vector<learning::EvaluationRecord>;

const learning::EvaluationRecord* findEvaluation(const Evaluations& evals, int g, const std::string& obj,
                                                 const std::string& heuristic) {
  for (const auto& e : evals)
    if (e.generation == g && e.object == obj && e.heuristic == heuristic) return &e;
  return nullptr;
}

// generations.csv: per generation |S_n|, m, BIC, seconds, and R's ε, post-optimized ε and success per object.
void writeGenerationsCsv(const std::filesystem::path& file, const Generations& gens, const Evaluations& evals,
                         const std::vector<std::string>& eval_objects) {
  std::ofstream csv(file);
  csv << "generation,new_samples,m,bic,seconds";
  for (const auto& n : eval_objects) csv << ",eps_" << n << "_cm";
  for (const auto& n : eval_objects) csv << ",eps_fit_" << n << "_cm";
  for (const auto& n : eval_objects) csv << ",success_" << n;
  csv << ",experiences\n";
  for (const auto& g : gens) {
    csv << g.generation << "," << g.new_samples << "," << g.components << "," << fmt(g.bic) << ","
        << fmt(g.durations.value("dreaming",
                                 g.durations.value("forest", 0.0) + g.durations.value("sampling", 0.0)));
    const auto column = [&](auto value) {
      for (const auto& n : eval_objects) {
        const auto* e = findEvaluation(evals, g.generation, n, "forest");
        csv << "," << (e ? value(*e) : "");
      }
    };
    column([](const auto& e) { return fmt(e.mean_epsilon_cm); });
    column([](const auto& e) { return fmt(extraMean(e.extra, "epsilon_fit_cm")); });
    column([](const auto& e) { return fmt(e.success_rate); });
    csv << "," << g.experiences << "\n";
  }
}

void writeEvaluationsCsv(const std::filesystem::path& file, const Evaluations& evals) {
  std::ofstream csv(file);
  csv << "generation,object,heuristic,grasps,success_rate,eps_cm_mean,eps_cm_std,eps_fit_cm_mean,eps_final_"
         "cm_mean,"
         "q1_mean,q1_std,time_s_mean,time_s_std\n";
  for (const auto& e : evals)
    csv << e.generation << "," << e.object << "," << e.heuristic << "," << e.grasps << ","
        << fmt(e.success_rate) << "," << fmt(e.mean_epsilon_cm) << "," << fmt(e.std_epsilon_cm) << ","
        << fmt(extraMean(e.extra, "epsilon_fit_cm")) << "," << fmt(extraMean(e.extra, "epsilon_final_cm"))
        << "," << fmt(e.mean_q1) << "," << fmt(e.std_q1) << "," << fmt(e.mean_time_s) << ","
        << fmt(e.std_time_s) << "\n";
}

// Fig. 6 (|S_n| per generation) and Fig. 7/8 (ε per generation, the kd-tree baseline dashed).
void writeEvolutionPlots(const std::filesystem::path& out, const std::string& run_name,
                         const Generations& gens, const Evaluations& evals,
                         const std::vector<std::string>& eval_objects) {
  std::vector<double> gx, sn;
  for (const auto& g : gens)
    if (g.generation > 0) {
      gx.push_back(g.generation);
      sn.push_back(static_cast<double>(g.new_samples));
    }
  writeLinePlot(out / "new_samples.png",
                {"|S_n|: new samples per generation (P.1, paper Fig. 6)", "generation", "|S_n|"},
                {{run_name, gx, sn, false}});
  std::vector<PlotSeries> eps;
  for (const auto& n : eval_objects) {
    PlotSeries s{n, {}, {}, false};
    for (const auto& g : gens)
      if (const auto* e = findEvaluation(evals, g.generation, n, "forest")) {
        s.x.push_back(g.generation);
        s.y.push_back(e->mean_epsilon_cm);
      }
    eps.push_back(s);
  }
  const double last = gens.empty() ? 1.0 : std::max(1, gens.back().generation);
  for (std::size_t k = 0; k < eval_objects.size(); ++k)
    if (const auto* e = findEvaluation(evals, 0, eval_objects[k], "kdtree"))
      eps.push_back({eval_objects[k] + " kd-tree",
                     {0.0, last},
                     {e->mean_epsilon_cm, e->mean_epsilon_cm},
                     true,
                     static_cast<int>(k)});
  writeLinePlot(out / "epsilon.png",
                {"epsilon of R's Theta_gamma per generation (P.2, Fig. 7)", "generation", "epsilon (cm)"},
                eps);
}

// Fig. 4: M_M of several generations projected on the principal components of the last one (CSV and PNG).
// Returns {"explained_variance", "generation"}.
Json writeManifoldPca(const std::filesystem::path& out, const learning::Memory& memory,
                      const Generations& gens) {
  const Eigen::MatrixXd L = memory.manifoldHistory(gens.back().generation);
  const Eigen::VectorXd mu = L.rowwise().mean();
  const Eigen::MatrixXd C =
      (L.colwise() - mu) * (L.colwise() - mu).transpose() / std::max<Eigen::Index>(1, L.cols() - 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(C);
  const Eigen::MatrixXd P = es.eigenvectors().rightCols(2).rowwise().reverse();  // d × 2, largest first
  const double explained = es.eigenvalues().tail(2).sum() / es.eigenvalues().sum();
  std::ofstream csv(out / "manifold_pca.csv");
  csv << "generation,kind,pc1,pc2\n";
  std::vector<int> show;
  const int G = gens.back().generation;
  for (int k = 0; k < 4; ++k) {
    const int g = G * k / 3;
    if (show.empty() || show.back() != g) show.push_back(g);
  }
  const auto experiences = memory.allExperiences();
  std::vector<ScatterPanel> panels;
  for (const auto& g : gens) {
    const Eigen::MatrixXd Y = P.transpose() * (memory.manifoldHistory(g.generation).colwise() - mu);
    for (Eigen::Index i = 0; i < Y.cols(); ++i)
      csv << g.generation << ",manifold," << fmt(Y(0, i)) << "," << fmt(Y(1, i)) << "\n";
    std::vector<Eigen::Vector2d> ex;
    for (const auto& e : experiences)
      if (e.generation + 1 == g.generation) {
        const Eigen::Vector2d y = P.transpose() * (e.q - mu);
        ex.push_back(y);
        csv << g.generation << ",experience," << fmt(y[0]) << "," << fmt(y[1]) << "\n";
      }
    if (std::find(show.begin(), show.end(), g.generation) == show.end()) continue;
    ScatterPanel p;
    p.title = "generation " + std::to_string(g.generation);
    p.points = Y.transpose();
    p.highlights.resize(static_cast<Eigen::Index>(ex.size()), 2);
    for (std::size_t i = 0; i < ex.size(); ++i)
      p.highlights.row(static_cast<Eigen::Index>(i)) = ex[i].transpose();
    panels.push_back(std::move(p));
  }
  char title[160];
  std::snprintf(
      title, sizeof(title),
      "M_M projected on the first two principal components of generation %d (%.0f%% of the variance); "
      "blue: M_E",
      G, 100 * explained);
  writeScatterPanels(out / "manifold_pca.png", title, "pc1 (rad)", "pc2 (rad)", panels);
  return Json{{"explained_variance", explained}, {"generation", G}};
}

}  // namespace

Json writeEvolutionReport(const std::filesystem::path& memory_file, const std::string& hand_name,
                          const std::vector<std::string>& eval_objects, const std::filesystem::path& out) {
  const auto hand = loadHand(hand_name);
  const auto memory = learning::Memory::open(memory_file, hand);
  std::filesystem::create_directories(out);
  const auto gens = memory->generations();
  const auto evals = memory->evaluations();
  writeGenerationsCsv(out / "generations.csv", gens, evals, eval_objects);
  writeEvaluationsCsv(out / "evaluations.csv", evals);
  writeEvolutionPlots(out, memory_file.stem().string(), gens, evals, eval_objects);
  const Json pca_info = gens.empty() ? Json() : writeManifoldPca(out, *memory, gens);
  return Json{{"generations_csv", (out / "generations.csv").string()},
              {"evaluations_csv", (out / "evaluations.csv").string()},
              {"new_samples_png", (out / "new_samples.png").string()},
              {"epsilon_png", (out / "epsilon.png").string()},
              {"manifold_pca_png", (out / "manifold_pca.png").string()},
              {"pca", pca_info}};
}

void writeNewSamplesComparison(const std::vector<std::filesystem::path>& dirs,
                               const std::filesystem::path& png) {
  std::vector<PlotSeries> series;
  for (const auto& d : dirs) {
    std::ifstream in(d / "generations.csv");
    if (!in)
      throw FileError(describeMismatch("run folder", "a generations.csv", (d / "generations.csv").string()));
    std::string line;
    std::getline(in, line);
    PlotSeries s{d.filename().string(), {}, {}, false};
    while (std::getline(in, line)) {
      const auto c1 = line.find(','), c2 = line.find(',', c1 + 1);
      const int g = std::stoi(line.substr(0, c1));
      if (g == 0) continue;
      s.x.push_back(g);
      s.y.push_back(std::stod(line.substr(c1 + 1, c2 - c1 - 1)));
    }
    series.push_back(std::move(s));
  }
  writeLinePlot(
      png, {"|S_n| per generation for several evolution speeds (P.1, paper Fig. 6)", "generation", "|S_n|"},
      series);
}

}  // namespace tipgrasp::apps
