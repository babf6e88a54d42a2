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

/// Not real-time safe. The calling thread leaves SCHED_FIFO for the normal
/// scheduler (threads inherit their creator's policy): for the health and
/// saver threads of a component whose loop, DDS threads and outbox senders
/// run under FIFO.
void use_normal_scheduler() noexcept;

}  // namespace engram::rt
