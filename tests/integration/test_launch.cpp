// engram-launch: starts two children, restarts one killed with SIGKILL,
// stops all on SIGTERM; a required component that cannot start fails it.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

namespace {
struct Launch {
  pid_t pid = -1;
  int fd = -1;
  std::string out;
  void start(const std::string& file) {
    int p[2];
    ASSERT_EQ(pipe(p), 0);
    pid = fork();
    if (pid == 0) {
      dup2(p[1], 1);
      dup2(p[1], 2);
      close(p[0]);
      execl(ENGRAM_LAUNCH_BIN, ENGRAM_LAUNCH_BIN, file.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    close(p[1]);
    fd = p[0];
    fcntl(fd, F_SETFL, O_NONBLOCK);
  }
  void pump() {
    char buf[4096];
    ssize_t n;
    while ((n = read(fd, buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  }
  // Waits until `re` matches the output; returns the first capture group.
  std::string wait_for(const std::string& re, double seconds = 20) {
    const std::regex r(re);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      pump();
      std::smatch m;
      if (std::regex_search(out, m, r)) return m.size() > 1 ? m[1].str() : m[0].str();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return {};
  }
  int wait_exit(double seconds = 20) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    int st = 0;
    while (std::chrono::steady_clock::now() < end) {
      pump();
      if (waitpid(pid, &st, WNOHANG) == pid) {
        pump();
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    kill(pid, SIGKILL);
    waitpid(pid, &st, 0);
    return -1;
  }
};

std::string write_launch(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}
bool alive(pid_t p) { return kill(p, 0) == 0; }
}  // namespace

TEST(Launch, StartsRestartsAndStops) {
  const auto file = write_launch("two.yaml",
                                 "name: two\nshm_clean: false\nbackoff_initial_s: 0.1\n"
                                 "components:\n"
                                 "  - name: alpha\n    binary: /bin/sh\n    args: ['-c', 'echo hello from alpha; exec sleep 60']\n    restart: on-failure\n"
                                 "  - name: beta\n    binary: /bin/sleep\n    args: ['60']\n");
  Launch l;
  l.start(file);
  const std::string a1 = l.wait_for(R"(started alpha pid (\d+))");
  const std::string b1 = l.wait_for(R"(started beta pid (\d+))");
  ASSERT_FALSE(a1.empty()) << l.out;
  ASSERT_FALSE(b1.empty()) << l.out;
  EXPECT_FALSE(l.wait_for(R"(\[alpha\] hello from alpha)").empty()) << l.out;  // output is prefixed

  kill(std::stoi(a1), SIGKILL);
  EXPECT_FALSE(l.wait_for(R"(alpha killed by signal 9)").empty()) << l.out;
  EXPECT_FALSE(l.wait_for(R"(restarting alpha)").empty()) << l.out;
  const std::string a2 = l.wait_for(R"(started alpha pid (\d+)[\s\S]*started alpha pid (\d+))");
  std::smatch m;
  std::regex_search(l.out, m, std::regex(R"(started alpha pid \d+[\s\S]*started alpha pid (\d+))"));
  ASSERT_EQ(m.size(), 2u) << l.out;
  const pid_t new_alpha = std::stoi(m[1].str());
  EXPECT_NE(new_alpha, std::stoi(a1));
  EXPECT_TRUE(alive(new_alpha));

  kill(l.pid, SIGTERM);
  EXPECT_EQ(l.wait_exit(), 0) << l.out;
  EXPECT_FALSE(alive(new_alpha));
  EXPECT_FALSE(alive(std::stoi(b1)));
  EXPECT_NE(l.out.find("all components stopped"), std::string::npos);
}

TEST(Launch, RequiredComponentThatCannotStartFailsTheLaunch) {
  const auto file = write_launch("missing.yaml",
                                 "shm_clean: false\nbackoff_initial_s: 0.05\n"
                                 "components:\n"
                                 "  - name: ok\n    binary: /bin/sleep\n    args: ['60']\n"
                                 "  - name: ghost\n    binary: /nonexistent/engram-ghost\n    restart: on-failure\n    max_restarts: 2\n");
  Launch l;
  l.start(file);
  EXPECT_NE(l.wait_exit(), 0) << l.out;
  EXPECT_NE(l.out.find("cannot start ghost"), std::string::npos) << l.out;
  EXPECT_NE(l.out.find("required component ghost failed"), std::string::npos) << l.out;
}

TEST(Launch, BadLaunchFileExitsTwo) {
  const auto file = write_launch("bad.yaml", "components:\n  - name: a\n    binary: /bin/true\n    restrat: always\n");
  Launch l;
  l.start(file);
  EXPECT_EQ(l.wait_exit(), 2);
  EXPECT_NE(l.out.find("unknown key 'restrat'"), std::string::npos) << l.out;
}

// Found by tests/fuzz/fuzz_launch: a key that is itself a list threw
// yaml-cpp's bad conversion out of the parser and ended engram-launch.
TEST(Launch, AKeyThatIsAListExitsTwoWithAMessage) {
  const auto file = write_launch("complex_key.yaml", "components:\n  - ? [name, x]\n    : a\n");
  Launch l;
  l.start(file);
  EXPECT_EQ(l.wait_exit(), 2);
  EXPECT_NE(l.out.find("expected plain keys and values"), std::string::npos) << l.out;
}

TEST(Launch, AComponentThatStopsPettingItsWatchdogIsKilledAndRestarted) {
#if defined(__SANITIZE_THREAD__)
  // The child is a real component with a Fast DDS participant, and Fast DDS
  // is not built with TSan: its reports would end the child (halt_on_error).
  GTEST_SKIP() << "needs a component with DDS, which the TSan build cannot run";
#endif
  // A real component (it pets while its loop runs); SIGSTOP is a hang as
  // seen from outside: no pets, and no exit either.
  const auto file = write_launch("watchdog.yaml",
                                 "name: wd\nshm_clean: false\nbackoff_initial_s: 0.1\nwatchdog_s: 1.0\n"
                                 "components:\n"
                                 "  - name: comp\n    binary: " ENGRAM_TEST_COMPONENT_BIN "\n"
                                 "    set: ['rt.fifo_priority=0']\n    env: {ENGRAM_DOMAIN: '208'}\n    restart: on-failure\n");
  Launch l;
  l.start(file);
  const std::string p1 = l.wait_for(R"(started comp pid (\d+))");
  ASSERT_FALSE(p1.empty()) << l.out;
  ASSERT_FALSE(l.wait_for(R"(comp ready \(watchdog 1\.0 s\))").empty()) << l.out;
  // Petting: still there after three watchdog periods.
  std::this_thread::sleep_for(std::chrono::seconds(3));
  l.pump();
  EXPECT_EQ(l.out.find("missed its watchdog"), std::string::npos) << l.out;
  EXPECT_TRUE(alive(std::stoi(p1)));

  kill(std::stoi(p1), SIGSTOP);
  EXPECT_FALSE(l.wait_for(R"(comp missed its watchdog)", 10).empty()) << l.out;
  EXPECT_FALSE(l.wait_for(R"(restarting comp)").empty()) << l.out;
  // wait_for returns the capture: the second start's pid, copied before
  // l.out grows again.
  const std::string p2 = l.wait_for(R"(started comp pid \d+[\s\S]*started comp pid (\d+))");
  ASSERT_FALSE(p2.empty()) << l.out;
  EXPECT_NE(p2, p1);
  EXPECT_FALSE(l.wait_for(R"(comp ready[\s\S]*comp ready)").empty()) << l.out;

  kill(l.pid, SIGTERM);
  EXPECT_EQ(l.wait_exit(), 0) << l.out;
  EXPECT_FALSE(alive(std::stoi(p2)));
}
