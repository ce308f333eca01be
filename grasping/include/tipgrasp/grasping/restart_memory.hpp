#pragma once
/// What earlier plans' restarts found, per object: the level-0 node tuples (after their level-0 climb) whose
/// restart gave the plan's grasp. A restart of a later plan on the same object may start its level-0 climb
/// at one of them (SearchOptions::restart_memory_probability) instead of at random.
///
/// Why: a restart's outcome is mostly decided by where its level-0 climb ends, so a cell that plans the
/// same object again and again can skip the failing regions (bench/results/INDEX.md).
///
/// A mutable workspace the caller owns and passes to GraspPlanner::plan; plans then depend on the history of
/// the memory they share (reproducible for a given sequence of plans). Objects are told apart by content hash
/// and the planner's objective (Q + αR and R alone keep separate records). Thread-safe.

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <vector>

#include "tipgrasp/core/rng.hpp"

namespace tipgrasp::grasping {

enum class PlannerObjective;

class RestartMemory {
 public:
  /// Keeps at most `capacity` tuples per object and objective, the oldest dropped first (≥ 1).
  explicit RestartMemory(std::size_t capacity = 64);
  /// A uniformly drawn recorded tuple of the object under the objective, or none if there is none.
  std::optional<std::vector<int>> draw(std::uint64_t object, PlannerObjective objective, Rng& rng) const;
  /// A restart from level-0 tuple `top` gave a plan's grasp on the object.
  void recordSuccess(std::uint64_t object, PlannerObjective objective, const std::vector<int>& top);
  /// Recorded tuples of the object under the objective.
  std::size_t size(std::uint64_t object, PlannerObjective objective) const;

 private:
  using Key = std::pair<std::uint64_t, int>;
  struct Ring {
    std::vector<std::vector<int>> tuples;
    std::size_t next = 0;  ///< the slot overwritten next once full
  };
  const Ring* find(std::uint64_t object, PlannerObjective objective) const;
  mutable std::mutex mutex_;
  std::map<Key, Ring> rings_;
  std::size_t capacity_;
};

}  // namespace tipgrasp::grasping
