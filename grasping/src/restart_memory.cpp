#include "tipgrasp/grasping/restart_memory.hpp"

#include <string>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/planner.hpp"

namespace tipgrasp::grasping {

RestartMemory::RestartMemory(std::size_t capacity) : capacity_(capacity) {
  if (capacity == 0)
    throw InvalidArgument(describeMismatch("RestartMemory capacity", "at least 1 tuple per object", "0"));
}

std::optional<std::vector<int>> RestartMemory::draw(std::uint64_t object, PlannerObjective objective,
                                                    Rng& rng) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = tuples_.find({object, static_cast<int>(objective)});
  if (it == tuples_.end() || it->second.empty()) return std::nullopt;
  return it->second[rng.uniformIndex(it->second.size())];
}

void RestartMemory::recordSuccess(std::uint64_t object, PlannerObjective objective,
                                  const std::vector<int>& top) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const Key key{object, static_cast<int>(objective)};
  auto& v = tuples_[key];
  if (v.size() < capacity_) {
    v.push_back(top);
    return;
  }
  auto& next = next_[key];
  v[next] = top;
  next = (next + 1) % capacity_;
}

std::size_t RestartMemory::size(std::uint64_t object, PlannerObjective objective) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = tuples_.find({object, static_cast<int>(objective)});
  return it == tuples_.end() ? 0 : it->second.size();
}

}  // namespace tipgrasp::grasping
