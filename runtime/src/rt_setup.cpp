#include "engram/runtime/rt_setup.hpp"

#include <fmt/core.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace engram::rt {

std::vector<std::string> apply_rt_settings(const RtSettings& s, const char* who) {
  std::vector<std::string> warnings;
  if (s.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    warnings.push_back(fmt::format("mlockall refused ({}); memory may be paged out", std::strerror(errno)));
  }
  if (!s.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int c : s.cpus) CPU_SET(c, &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (rc != 0) {
      warnings.push_back(fmt::format("CPU affinity refused ({})", std::strerror(rc)));
    }
  }
  if (s.fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = s.fifo_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc != 0) {
      warnings.push_back(fmt::format("SCHED_FIFO priority {} refused ({}); running with the default scheduler "
                                     "(grant rtprio in /etc/security/limits.conf or run with CAP_SYS_NICE)",
                                     s.fifo_priority, std::strerror(rc)));
    }
  }
  for (const auto& w : warnings) fmt::print(stderr, "{}: warning: {}\n", who, w);
  return warnings;
}

}  // namespace engram::rt

namespace engram::rt {

void use_normal_scheduler() noexcept {
  sched_param sp{};
  sp.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
}

}  // namespace engram::rt
