#pragma once
// Wakeup: a counting semaphore that one thread waits on and any thread (a
// DDS listener, a signal handler) posts. Waits are on CLOCK_MONOTONIC
// (sem_clockwait), so a step of the wall clock (NTP, a person setting the
// date) neither shortens nor stretches them.
#include <semaphore.h>

#include <cerrno>
#include <cstdint>
#include <ctime>

#include "engram/runtime/clock.hpp"

namespace engram::rt {

class Wakeup {
 public:
  Wakeup() { sem_init(&sem_, 0, 0); }
  ~Wakeup() { sem_destroy(&sem_); }
  Wakeup(const Wakeup&) = delete;
  Wakeup& operator=(const Wakeup&) = delete;
  /// Real-time safe and async-signal-safe (a futex wake).
  void post() noexcept { sem_post(&sem_); }
  /// Waits until posted or until the CLOCK_MONOTONIC time `deadline_ns`;
  /// false on timeout. Posts that piled up while nobody waited are taken
  /// together, so a waiter that drains its queue after each wake-up is not
  /// woken again for samples it already took. Blocks: for the loop's own
  /// release wait, or a non-real-time thread.
  bool wait_until(std::int64_t deadline_ns) noexcept {
    const timespec ts = to_timespec(deadline_ns);
    int rc;
    while ((rc = sem_clockwait(&sem_, CLOCK_MONOTONIC, &ts)) != 0 && errno == EINTR) {
    }
    if (rc == 0)
      while (sem_trywait(&sem_) == 0) {
      }
    return rc == 0;
  }
  /// The same, for at most `timeout_ns` from now.
  bool wait_for(std::int64_t timeout_ns) noexcept { return wait_until(monotonic_ns() + timeout_ns); }

 private:
  sem_t sem_;
};

}  // namespace engram::rt
