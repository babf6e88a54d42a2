#include "engram/runtime/service_notify.hpp"

#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>

namespace engram::rt {

bool notify_address(const std::string& path, sockaddr_un& a, socklen_t& len) noexcept {
  if (path.empty() || path.size() >= sizeof(a.sun_path)) return false;
  std::memset(&a, 0, sizeof a);
  a.sun_family = AF_UNIX;
  std::memcpy(a.sun_path, path.data(), path.size());
  if (path[0] == '@') a.sun_path[0] = '\0';  // the abstract namespace
  else if (path[0] != '/') return false;
  len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path.size());
  return true;
}

ServiceNotifier::ServiceNotifier() {
  const char* sock = std::getenv("NOTIFY_SOCKET");
  if (!sock || !*sock) return;
  if (!notify_address(sock, addr_, addr_len_)) return;
  path_ = sock;
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) return;
  if (const char* us = std::getenv("WATCHDOG_USEC")) {
    const char* pid = std::getenv("WATCHDOG_PID");
    const bool mine = !pid || std::strtol(pid, nullptr, 10) == static_cast<long>(::getpid());
    const long long v = std::strtoll(us, nullptr, 10);
    if (mine && v > 0) watchdog_ns_ = static_cast<std::int64_t>(v) * 1000;
  }
}

ServiceNotifier::~ServiceNotifier() {
  if (fd_ >= 0) ::close(fd_);
}

bool ServiceNotifier::notify(const std::string& text) noexcept {
  if (fd_ < 0) return false;
  return ::sendto(fd_, text.data(), text.size(), MSG_DONTWAIT | MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(&addr_),
                  addr_len_) ==
         static_cast<ssize_t>(text.size());
}

}  // namespace engram::rt
