#pragma once
// The service manager's readiness and watchdog protocol (systemd's
// sd_notify, spoken directly: a datagram to the socket NOTIFY_SOCKET names;
// engram-launch listens the same way). No library and no systemd needed: a
// process started by neither finds no NOTIFY_SOCKET and sends nothing.
//  - READY=1 once the component is active;
//  - WATCHDOG=1 every half of WATCHDOG_USEC, but only while the periodic
//    loop keeps cycling with at least one cycle on time since the last pet
//    (LoopPet): a hung or starved loop stops the pets and the manager
//    restarts it; a loop that merely misses a deadline does not;
//  - STOPPING=1 on the way out.
// Nothing here is real-time safe: it runs on the health thread.
#include <sys/socket.h>
#include <sys/un.h>

#include <cstdint>
#include <string>

namespace engram::rt {

/// Not real-time safe. The socket address NOTIFY_SOCKET names: an absolute
/// path, or "@name" in the abstract namespace. False for anything else.
bool notify_address(const std::string& name, sockaddr_un& out, socklen_t& len) noexcept;

class ServiceNotifier {
 public:
  /// Not real-time safe. Reads NOTIFY_SOCKET, WATCHDOG_USEC and WATCHDOG_PID
  /// (a watchdog meant for another process is ignored) from the environment.
  ServiceNotifier();
  ~ServiceNotifier();
  ServiceNotifier(const ServiceNotifier&) = delete;
  ServiceNotifier& operator=(const ServiceNotifier&) = delete;

  bool enabled() const noexcept { return fd_ >= 0; }
  /// The pet interval: half of WATCHDOG_USEC; 0 without a watchdog.
  std::int64_t pet_interval_ns() const noexcept { return watchdog_ns_ / 2; }
  /// Not real-time safe (a non-blocking send). False when nothing listens.
  bool notify(const std::string& text) noexcept;
  /// The socket's name, for messages.
  const std::string& socket() const noexcept { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
  sockaddr_un addr_{};  // resolved once from NOTIFY_SOCKET
  socklen_t addr_len_ = 0;
  std::int64_t watchdog_ns_ = 0;
};

/// Whether the loop earned a pet since the last call: it cycled, and at
/// least one of those cycles kept its deadline. Real-time safe.
class LoopPet {
 public:
  bool earned(std::uint64_t cycles, std::uint64_t deadline_misses) noexcept {
    const bool ok = cycles > cycles_ && (cycles - cycles_) > (deadline_misses - misses_);
    cycles_ = cycles;
    misses_ = deadline_misses;
    return ok;
  }

 private:
  std::uint64_t cycles_ = 0, misses_ = 0;
};

}  // namespace engram::rt
