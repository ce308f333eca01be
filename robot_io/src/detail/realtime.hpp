#pragma once
// Real-time scheduling for the drivers' and the simulators' cycle loops.
#include <pthread.h>
#include <sched.h>

namespace tipgrasp::robot_io::detail {

// Asks SCHED_FIFO at `priority` (1..99) for the calling thread; true if granted (needs CAP_SYS_NICE or
// root; else the thread keeps its policy).
inline bool requestRealtimePriority(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
}

}  // namespace tipgrasp::robot_io::detail
