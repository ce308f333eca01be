#pragma once
/// The baseline reachability heuristic of the paper's prior work [14]: a kd-tree (nanoflann) over the grasp
/// codes of uniformly sampled C_free configurations. R(γ) = −‖C(γ) − C(F(Θ*))‖ for the nearest stored Θ*, Θ_γ
/// = Θ*.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/grasping/reachability_heuristic.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/kinematics/self_collision.hpp"

namespace tipgrasp::learning {

struct KdTreeHeuristicOptions {
  /// Number of uniform C_free samples stored (the issue asks for ≥ 10^5).
  std::size_t num_samples = 100000;
  /// Seed of the C_free sampling.
  std::uint64_t seed = 1;
  /// Position weight of the grasp code (1/m): with 10, a 1 cm change of a fingertip distance weighs as much
  /// as a 0.1 change of a normal distance. The same weight the HFTS clusters with.
  double code_position_weight = 10.0;
};

Json toJson(const KdTreeHeuristicOptions& options);

class KdTreeHeuristic final : public grasping::ReachabilityHeuristic {
 public:
  /// Samples C_free and builds the tree. Throws ModelError if C_free yields no samples.
  static std::shared_ptr<const KdTreeHeuristic> build(const kinematics::HandModel& hand,
                                                      const kinematics::SelfCollisionChecker& checker,
                                                      const KdTreeHeuristicOptions& options = {});
  /// Loads the samples from `cache_dir` when a file for this hand's content, size, seed and code weight is
  /// there and sound; else builds and writes it (a failed write is not an error).
  static std::shared_ptr<const KdTreeHeuristic> loadOrBuild(const kinematics::HandModel& hand,
                                                            const kinematics::SelfCollisionChecker& checker,
                                                            const KdTreeHeuristicOptions& options,
                                                            const std::filesystem::path& cache_dir,
                                                            bool* loaded = nullptr);
  ~KdTreeHeuristic() override;

  grasping::ReachabilityEstimate evaluate(const GraspCode& code,
                                          double centroid_distance = 0.0) const override;
  GraspCodeOptions codeOptions() const override { return GraspCodeOptions{options_.code_position_weight}; }
  std::string name() const override { return "kdtree"; }

  std::size_t numSamples() const { return static_cast<std::size_t>(configurations_.cols()); }
  /// d × n stored configurations and their (code size) × n codes.
  const Eigen::MatrixXd& configurations() const { return configurations_; }
  const Eigen::MatrixXd& codes() const { return codes_; }
  /// Share of C_free draws rejected for self-collision while sampling (0 if loaded from cache).
  double rejectionRate() const { return rejection_rate_; }

 private:
  KdTreeHeuristic() = default;
  void buildIndex();
  struct Index;
  KdTreeHeuristicOptions options_;
  Eigen::MatrixXd configurations_, codes_;
  double rejection_rate_ = 0.0;
  std::unique_ptr<Index> index_;
};

}  // namespace tipgrasp::learning
