#include "tipgrasp/kinematics/configuration_sampling.hpp"

#include <vector>

namespace tipgrasp::kinematics {

Eigen::VectorXd sampleUniformConfiguration(const HandModel& model, Rng& rng) {
  Eigen::VectorXd q(model.numActuated());
  for (int k = 0; k < q.size(); ++k) q[k] = rng.uniform(model.lowerLimits()[k], model.upperLimits()[k]);
  return q;
}

bool isFree(const HandModel& model, const SelfCollisionChecker& checker, const Eigen::VectorXd& q,
            HandData& data) {
  if (q.size() != model.numActuated() || !q.allFinite()) return false;
  if ((q.array() < model.lowerLimits().array()).any() || (q.array() > model.upperLimits().array()).any())
    return false;
  forwardKinematics(model, q, data);
  return !checker.inCollision(data);
}

FreeSamplingResult sampleFreeConfigurations(const HandModel& model, const SelfCollisionChecker& checker,
                                            std::size_t count, Rng& rng, const FreeSamplingOptions& options) {
  FreeSamplingResult result;
  const std::size_t max_attempts =
      options.max_attempts > 0 ? options.max_attempts : 1000 * std::max<std::size_t>(count, 1);
  HandData data(model);
  std::vector<Eigen::VectorXd> kept;
  kept.reserve(count);
  while (kept.size() < count) {
    if (result.attempts >= max_attempts) {
      result.status = FreeSamplingResult::Status::AttemptLimitReached;
      break;
    }
    ++result.attempts;
    Eigen::VectorXd q = sampleUniformConfiguration(model, rng);
    forwardKinematics(model, q, data);
    if (!checker.inCollision(data)) kept.push_back(std::move(q));
  }
  result.samples.resize(model.numActuated(), static_cast<Eigen::Index>(kept.size()));
  for (std::size_t i = 0; i < kept.size(); ++i) result.samples.col(static_cast<Eigen::Index>(i)) = kept[i];
  return result;
}

}  // namespace tipgrasp::kinematics
