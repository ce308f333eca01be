#include "tipgrasp/grasping/restart_memory.hpp"

#include <string>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/planner.hpp"

namespace tipgrasp::grasping {

RestartMemory::RestartMemory(std::size_t capacity) : capacity_(capacity) {
  if (capacity == 0)
    throw InvalidArgument(describeMismatch("RestartMemory capacity", "at least 1 tuple per object", "0"));
}

const RestartMemory::Ring* RestartMemory::find(std::uint64_t object, PlannerObjective objective) const {
  const auto it = rings_.find({object, static_cast<int>(objective)});
  return it == rings_.end() ? nullptr : &it->second;
}

std::optional<std::vector<int>> RestartMemory::draw(std::uint64_t object, PlannerObjective objective,
                                                    Rng& rng) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const Ring* ring = find(object, objective);
  if (!ring || ring->tuples.empty()) return std::nullopt;
  return ring->tuples[rng.uniformIndex(ring->tuples.size())];
}

void RestartMemory::recordSuccess(std::uint64_t object, PlannerObjective objective,
                                  const std::vector<int>& top) {
  const std::lock_guard<std::mutex> lock(mutex_);
  auto& ring = rings_[{object, static_cast<int>(objective)}];
  if (ring.tuples.size() < capacity_) {
    ring.tuples.push_back(top);
    return;
  }
  ring.tuples[ring.next] = top;
  ring.next = (ring.next + 1) % capacity_;
}

std::size_t RestartMemory::size(std::uint64_t object, PlannerObjective objective) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const Ring* ring = find(object, objective);
  return ring ? ring->tuples.size() : 0;
}

}  // namespace tipgrasp::grasping
