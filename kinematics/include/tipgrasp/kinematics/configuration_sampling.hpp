#pragma once
/// Seeded uniform sampling of C_free: configurations within the joint limits with no self-collision.

#include <Eigen/Core>
#include <cstddef>

#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/kinematics/self_collision.hpp"

namespace tipgrasp::kinematics {

struct FreeSamplingOptions {
  /// Stop after this many draws in total, to bound the time on a hand whose C_free is tiny.
  /// 0 means 1000 × the number of samples asked for.
  std::size_t max_attempts = 0;
};

struct FreeSamplingResult {
  enum class Status { Complete, AttemptLimitReached };
  Status status = Status::Complete;
  /// d × n: one collision-free configuration per column.
  Eigen::MatrixXd samples;
  /// Draws made, accepted or not.
  std::size_t attempts = 0;

  /// Share of draws rejected for self-collision.
  double rejectionRate() const {
    return attempts == 0 ? 0.0 : 1.0 - static_cast<double>(samples.cols()) / static_cast<double>(attempts);
  }
};

/// Draws configurations uniformly within the limits and keeps the collision-free ones until `count` are kept.
FreeSamplingResult sampleFreeConfigurations(const HandModel& model, const SelfCollisionChecker& checker,
                                            std::size_t count, Rng& rng,
                                            const FreeSamplingOptions& options = {});

/// Uniform within the joint limits (no collision check).
Eigen::VectorXd sampleUniformConfiguration(const HandModel& model, Rng& rng);

/// True if q is within limits and collision-free. `data` is the caller's workspace.
bool isFree(const HandModel& model, const SelfCollisionChecker& checker, const Eigen::VectorXd& q,
            HandData& data);

}  // namespace tipgrasp::kinematics
