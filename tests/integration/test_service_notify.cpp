// A component under a service manager: READY=1 once active, WATCHDOG=1 at
// half of WATCHDOG_USEC while its loop cycles on time and none while it is
// stopped (SIGSTOP: what a hang looks like from outside), STOPPING=1 on
// the way out. The manager here is a datagram socket the test listens on,
// as systemd and engram-launch do.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstddef>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "engram/runtime/service_notify.hpp"

using engram::rt::LoopPet;

namespace {

using Clock = std::chrono::steady_clock;

struct Listener {
  int fd = -1;
  std::string name;
  explicit Listener(const std::string& n) : name("@" + n) {
    fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::memcpy(a.sun_path + 1, n.data(), n.size());
    const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + n.size());
    if (bind(fd, reinterpret_cast<sockaddr*>(&a), len) != 0) {
      close(fd);
      fd = -1;
    }
  }
  ~Listener() {
    if (fd >= 0) close(fd);
  }
  // Messages received within `seconds`.
  std::vector<std::string> collect(double seconds) {
    std::vector<std::string> got;
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    char buf[512];
    while (Clock::now() < end) {
      const ssize_t n = recv(fd, buf, sizeof buf, 0);
      if (n > 0) got.emplace_back(buf, static_cast<std::size_t>(n));
      else std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return got;
  }
};

int count_of(const std::vector<std::string>& v, const std::string& what) {
  int n = 0;
  for (const auto& m : v) n += m.find(what) != std::string::npos;
  return n;
}

}  // namespace

TEST(LoopPet, APetIsEarnedByCyclingWithAtLeastOneCycleOnTime) {
  LoopPet p;
  EXPECT_TRUE(p.earned(10, 0));
  EXPECT_FALSE(p.earned(10, 0)) << "no cycle since the last pet: hung";
  EXPECT_TRUE(p.earned(20, 3)) << "a few late cycles among on-time ones";
  EXPECT_FALSE(p.earned(25, 8)) << "every cycle since the last pet was late: starved";
  EXPECT_TRUE(p.earned(26, 8));
}

TEST(ServiceNotify, AComponentIsReadyPetsItsWatchdogWhileItsLoopRunsAndSaysWhenItStops) {
  const std::string name = "engram-test-notify-" + std::to_string(getpid());
  Listener l(name);
  ASSERT_GE(l.fd, 0);
  const pid_t pid = fork();
  if (pid == 0) {
    setenv("NOTIFY_SOCKET", l.name.c_str(), 1);
    setenv("WATCHDOG_USEC", "400000", 1);
    setenv("ENGRAM_DOMAIN", "209", 1);
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 1);
    execl(ENGRAM_TEST_COMPONENT_BIN, ENGRAM_TEST_COMPONENT_BIN, "--set", "rt.fifo_priority=0", static_cast<char*>(nullptr));
    _exit(127);
  }
  ASSERT_GT(pid, 0);
  // READY=1 first (however long the start takes: sanitizer builds are slow).
  std::vector<std::string> first;
  for (int i = 0; i < 100 && first.empty(); ++i) first = l.collect(0.1);
  ASSERT_FALSE(first.empty()) << "nothing from the component";
  EXPECT_EQ(first.front().rfind("READY=1", 0), 0u) << first.front();
  const auto pets = l.collect(2.0);
  EXPECT_GE(count_of(pets, "WATCHDOG=1"), 6) << "pets every 0.2 s";

  kill(pid, SIGSTOP);
  (void)l.collect(0.1);  // one in flight
  const auto stopped = l.collect(1.0);
  EXPECT_EQ(count_of(stopped, "WATCHDOG=1"), 0) << "a stopped process pets nothing";
  kill(pid, SIGCONT);
  const auto again = l.collect(1.0);
  EXPECT_GE(count_of(again, "WATCHDOG=1"), 2);

  kill(pid, SIGTERM);
  const auto last = l.collect(1.5);
  EXPECT_EQ(count_of(last, "STOPPING=1"), 1);
  int st = 0;
  waitpid(pid, &st, 0);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
}

TEST(ServiceNotify, WithoutAManagerNothingIsSent) {
  unsetenv("NOTIFY_SOCKET");
  engram::rt::ServiceNotifier n;
  EXPECT_FALSE(n.enabled());
  EXPECT_EQ(n.pet_interval_ns(), 0);
  EXPECT_FALSE(n.notify("READY=1"));
  setenv("NOTIFY_SOCKET", "relative/path", 1);  // neither absolute nor abstract: ignored
  engram::rt::ServiceNotifier bad;
  EXPECT_FALSE(bad.enabled());
  setenv("NOTIFY_SOCKET", "@x", 1);
  setenv("WATCHDOG_USEC", "1000000", 1);
  setenv("WATCHDOG_PID", "1", 1);  // another process's watchdog
  engram::rt::ServiceNotifier other;
  EXPECT_TRUE(other.enabled());
  EXPECT_EQ(other.pet_interval_ns(), 0);
  unsetenv("NOTIFY_SOCKET");
  unsetenv("WATCHDOG_USEC");
  unsetenv("WATCHDOG_PID");
}
