#pragma once
/// Self-collision of a hand with FCL over the links' collision geometry (box, cylinder, sphere, mesh).
/// Adjacent links (sharing a joint) and the sidecar's listed pairs are excluded.

#include <memory>
#include <utility>
#include <vector>

#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::kinematics {

/// Immutable collision geometry of one HandModel. Const methods are thread-safe.
class SelfCollisionChecker {
 public:
  explicit SelfCollisionChecker(const HandModel& model);
  ~SelfCollisionChecker();
  SelfCollisionChecker(SelfCollisionChecker&&) noexcept;
  SelfCollisionChecker& operator=(SelfCollisionChecker&&) noexcept;

  /// True if any checked link pair overlaps at the link poses in `data` (after forwardKinematics).
  bool inCollision(const HandData& data) const;
  /// Every overlapping link pair (a < b, link indices), for diagnostics.
  std::vector<std::pair<int, int>> collidingPairs(const HandData& data) const;
  /// Number of link pairs that are checked.
  std::size_t numCheckedPairs() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tipgrasp::kinematics
