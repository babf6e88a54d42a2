#pragma once
// Real-time setup of the calling thread/process from config: SCHED_FIFO,
// CPU affinity, mlockall. What the system refuses is reported as a warning
// naming it, and the program goes on (a laptop without rtprio still runs).
#include <string>
#include <vector>

namespace engram::rt {

struct RtSettings {
  int fifo_priority = 0;       // 0 = leave the default scheduler
  std::vector<int> cpus;       // empty = no affinity
  bool lock_memory = false;    // mlockall(MCL_CURRENT | MCL_FUTURE)
};

/// Not real-time safe: call before the loop starts, from the thread that
/// will run it. Returns one warning per refused request (also printed).
std::vector<std::string> apply_rt_settings(const RtSettings& s, const char* who);

}  // namespace engram::rt
