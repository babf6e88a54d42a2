#include "launcher.hpp"

#include <fcntl.h>
#include <fmt/core.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "engram/runtime/clock.hpp"
#include "engram/runtime/service_notify.hpp"

namespace fs = std::filesystem;

namespace engram::launch {
namespace {

int g_signal_pipe[2] = {-1, -1};

extern "C" void on_signal(int sig) {
  const int saved = errno;
  const char c = static_cast<char>(sig);
  [[maybe_unused]] ssize_t n = write(g_signal_pipe[1], &c, 1);
  errno = saved;
}

bool executable(const fs::path& p) {
  std::error_code ec;  // a name too long to look up is simply not an executable
  return access(p.c_str(), X_OK) == 0 && fs::is_regular_file(p, ec);
}

std::string resolve_binary(const std::string& bin, const fs::path& base, const fs::path& bin_dir) {
  if (bin.find('/') != std::string::npos) {
    fs::path p = fs::path(bin).is_absolute() ? fs::path(bin) : base / bin;
    return p.lexically_normal().string();
  }
  if (executable(bin_dir / bin)) return (bin_dir / bin).string();
  if (const char* path = std::getenv("PATH")) {
    std::string s = path;
    std::size_t start = 0;
    while (start <= s.size()) {
      const auto end = s.find(':', start);
      const fs::path dir = s.substr(start, end == std::string::npos ? std::string::npos : end - start);
      if (!dir.empty() && executable(dir / bin)) return (dir / bin).string();
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  return (bin_dir / bin).string();  // reported as missing when started
}

// ${NAME} and ${NAME:-default} from the environment, so that one launch file
// serves several machines and state folders; ${launch_dir} is the folder of
// the launch file. A default may itself use ${launch_dir}.
std::string g_launch_dir;
std::string expand(const std::string& in) {
  std::string out;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] == '$' && i + 1 < in.size() && in[i + 1] == '{') {
      std::size_t end = std::string::npos;
      for (std::size_t j = i + 2, depth = 1; j < in.size(); ++j) {
        if (in[j] == '{') ++depth;
        if (in[j] == '}' && --depth == 0) {
          end = j;
          break;
        }
      }
      if (end != std::string::npos) {
        std::string name = in.substr(i + 2, end - i - 2), def;
        const auto dash = name.find(":-");
        if (dash != std::string::npos) {
          def = name.substr(dash + 2);
          name = name.substr(0, dash);
        }
        if (name == "launch_dir") {
          out += g_launch_dir;
        } else {
          const char* v = std::getenv(name.c_str());
          out += v && *v ? std::string(v) : expand(def);
        }
        i = end;
        continue;
      }
    }
    out += in[i];
  }
  return out;
}
std::vector<std::string> expand_all(std::vector<std::string> v) {
  for (auto& s : v) s = expand(s);
  return v;
}

Status check_keys(const YAML::Node& n, const std::set<std::string>& known, const std::string& where,
                  const std::string& file) {
  for (const auto& kv : n) {
    const auto k = kv.first.as<std::string>();
    if (!known.count(k)) {
      std::string list;
      for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
      return make_error(fmt::format("launch file {}: unknown key '{}' in {} (known: {})", file, k, where, list), 2);
    }
  }
  return {};
}

struct Child {
  const ComponentSpec* spec = nullptr;
  pid_t pid = -1;
  int out_fd = -1;
  std::string partial;
  int restarts = 0;
  double next_start = 0;  // monotonic seconds; >0 means a restart is scheduled
  bool done = false;      // ended for good
  int last_status = 0;
  int notify_fd = -1;     // the child's NOTIFY_SOCKET, when it has a watchdog
  std::string notify_name;
  bool ready = false;
  double last_pet = 0;    // monotonic seconds
  bool watchdog_killed = false;
};

double now_s() { return static_cast<double>(rt::monotonic_ns()) / 1e9; }

std::string describe_status(int status) {
  if (WIFEXITED(status)) return fmt::format("exited with code {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {} ({})", WTERMSIG(status), strsignal(WTERMSIG(status)));
  return "ended";
}

void open_notify(Child& c);

bool start_child(Child& c) {
  const ComponentSpec& s = *c.spec;
  if (!executable(s.binary)) {
    fmt::print(stderr, "[launch] cannot start {}: {} is not an executable file\n", s.name, s.binary);
    c.last_status = 127 << 8;
    return false;
  }
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    fmt::print(stderr, "[launch] cannot start {}: pipe: {}\n", s.name, std::strerror(errno));
    return false;
  }
  std::vector<std::string> argv_s{s.binary};
  if (!s.config.empty()) {
    argv_s.push_back("--config");
    argv_s.push_back(s.config);
  }
  for (const auto& set : s.sets) {
    argv_s.push_back("--set");
    argv_s.push_back(set);
  }
  argv_s.insert(argv_s.end(), s.args.begin(), s.args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);

  if (s.watchdog_s > 0 && c.notify_fd < 0) open_notify(c);
  const pid_t pid = fork();
  if (pid < 0) {
    fmt::print(stderr, "[launch] cannot start {}: fork: {}\n", s.name, std::strerror(errno));
    close(fds[0]);
    close(fds[1]);
    return false;
  }
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    signal(SIGPIPE, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    // Ctrl-C in a terminal goes to the launcher, which forwards it in order.
    setpgid(0, 0);
    for (const auto& [k, v] : s.env) setenv(k.c_str(), v.c_str(), 1);
    if (!c.notify_name.empty()) {
      setenv("NOTIFY_SOCKET", c.notify_name.c_str(), 1);
      setenv("WATCHDOG_USEC", std::to_string(static_cast<long long>(s.watchdog_s * 1e6)).c_str(), 1);
      unsetenv("WATCHDOG_PID");
    }
    execv(argv[0], argv.data());
    dprintf(STDERR_FILENO, "exec %s: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
  close(fds[1]);
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  c.pid = pid;
  c.out_fd = fds[0];
  c.next_start = 0;
  c.ready = false;
  c.watchdog_killed = false;
  c.last_pet = now_s();
  fmt::print("[launch] started {} pid {}\n", s.name, pid);
  std::fflush(stdout);
  return true;
}

void open_notify(Child& c) {
  // An abstract datagram socket per child, named after the launcher and the child.
  const std::string name = fmt::format("@engram-launch-{}-{}", ::getpid(), c.spec->name);
  sockaddr_un a{};
  socklen_t len = 0;
  if (!rt::notify_address(name, a, len)) return;
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), len) != 0) {
    fmt::print(stderr, "[launch] warning: no watchdog for {}: bind: {}\n", c.spec->name, std::strerror(errno));
    ::close(fd);
    return;
  }
  c.notify_fd = fd;
  c.notify_name = name;
}

// READY=1 and WATCHDOG=1 from the child.
void read_notify(Child& c) {
  if (c.notify_fd < 0) return;
  char buf[1024];
  ssize_t n;
  while ((n = ::recv(c.notify_fd, buf, sizeof buf, 0)) > 0) {
    if (c.pid < 0) continue;  // a message from a child that has ended
    const std::string msg(buf, static_cast<std::size_t>(n));
    if (msg.find("READY=1") != std::string::npos && !c.ready) {
      c.ready = true;
      fmt::print("[launch] {} ready (watchdog {:.1f} s)\n", c.spec->name, c.spec->watchdog_s);
    }
    if (msg.find("WATCHDOG=1") != std::string::npos || msg.find("READY=1") != std::string::npos) c.last_pet = now_s();
  }
}

void drain(Child& c, bool final) {
  if (c.out_fd < 0) return;
  char buf[4096];
  for (;;) {
    const ssize_t n = read(c.out_fd, buf, sizeof buf);
    if (n > 0) {
      c.partial.append(buf, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
      close(c.out_fd);
      c.out_fd = -1;
      final = true;
    }
    break;
  }
  std::size_t pos;
  while ((pos = c.partial.find('\n')) != std::string::npos) {
    fmt::print("[{}] {}\n", c.spec->name, c.partial.substr(0, pos));
    c.partial.erase(0, pos + 1);
  }
  if (final && !c.partial.empty()) {
    fmt::print("[{}] {}\n", c.spec->name, c.partial);
    c.partial.clear();
  }
  std::fflush(stdout);
}

void clean_shm() {
  // Stale Fast DDS shared-memory segments after a crash make new participants
  // fail to open their ports; `fastdds shm clean` removes the unused ones.
  const pid_t pid = fork();
  if (pid == 0) {
    int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, STDOUT_FILENO);
    dup2(devnull, STDERR_FILENO);
    execlp("fastdds", "fastdds", "shm", "clean", static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  if (pid > 0) waitpid(pid, &status, 0);
  if (pid < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fmt::print(stderr, "[launch] warning: 'fastdds shm clean' did not run (install fastdds-tools); "
                       "stale shared memory from a crash is left in /dev/shm\n");
  }
}

}  // namespace

Result<LaunchSpec> load_launch_file(const std::string& path, const std::string& self_dir) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(fmt::format("launch file {} cannot be read", path), 2);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return make_error(fmt::format("launch file {} cannot be read", path), 2);
  return load_launch_text(text.str(), path, self_dir);
}

namespace {
Result<LaunchSpec> parse_launch_text(const std::string& text, const std::string& path, const std::string& self_dir);
}

Result<LaunchSpec> load_launch_text(const std::string& text, const std::string& path, const std::string& self_dir) {
  try {
    return parse_launch_text(text, path, self_dir);
  } catch (const YAML::Exception& e) {
    // Valid YAML of the wrong shape the checks below did not foresee (a key
    // that is itself a list, found by tests/fuzz/fuzz_launch).
    return make_error(fmt::format("launch file {}: line {}, column {}: expected plain keys and values ({})", path,
                                  e.mark.line + 1, e.mark.column + 1, e.msg), 2);
  } catch (const std::exception& e) {
    return make_error(fmt::format("launch file {}: {}", path, e.what()), 2);
  }
}

namespace {
Result<LaunchSpec> parse_launch_text(const std::string& text, const std::string& path, const std::string& self_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return make_error(fmt::format("launch file {}: not valid YAML: {} (line {})", path, e.msg, e.mark.line + 1), 2);
  }
  if (!root.IsMap()) return make_error(fmt::format("launch file {}: expected a mapping at the top", path), 2);
  if (auto st = check_keys(root, {"name", "bin_dir", "shm_clean", "stop_timeout_s", "backoff_initial_s",
                                  "backoff_max_s", "watchdog_s", "components"}, "the top level", path); !st)
    return st.error();
  std::error_code abs_ec;
  const fs::path base = fs::absolute(path, abs_ec).parent_path();
  g_launch_dir = base.lexically_normal().string();
  LaunchSpec spec;
  fs::path bin_dir = self_dir;
  try {
    spec.name = root["name"] ? root["name"].as<std::string>() : fs::path(path).stem().string();
    if (root["bin_dir"]) bin_dir = (base / root["bin_dir"].as<std::string>()).lexically_normal();
    if (const char* env = std::getenv("ENGRAM_BIN_DIR")) bin_dir = env;
    if (root["shm_clean"]) spec.shm_clean = root["shm_clean"].as<bool>();
    if (root["stop_timeout_s"]) spec.stop_timeout_s = root["stop_timeout_s"].as<double>();
    if (root["backoff_initial_s"]) spec.backoff_initial_s = root["backoff_initial_s"].as<double>();
    if (root["backoff_max_s"]) spec.backoff_max_s = root["backoff_max_s"].as<double>();
    if (root["watchdog_s"]) spec.watchdog_s = root["watchdog_s"].as<double>();
  } catch (const YAML::Exception& e) {
    return make_error(fmt::format("launch file {}: {} (line {})", path, e.msg, e.mark.line + 1), 2);
  }
  const YAML::Node comps = root["components"];
  if (!comps || !comps.IsSequence() || comps.size() == 0) {
    return make_error(fmt::format("launch file {}: 'components' must be a non-empty list", path), 2);
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < comps.size(); ++i) {
    const YAML::Node n = comps[i];
    const std::string where = fmt::format("components[{}]", i);
    if (!n.IsMap()) return make_error(fmt::format("launch file {}: {} must be a mapping", path, where), 2);
    if (auto st = check_keys(n, {"name", "binary", "args", "config", "set", "env", "restart", "required",
                                 "max_restarts", "watchdog_s"}, where, path); !st)
      return st.error();
    ComponentSpec c;
    try {
      if (!n["name"] || !n["binary"]) {
        return make_error(fmt::format("launch file {}: {} needs 'name' and 'binary'", path, where), 2);
      }
      c.name = n["name"].as<std::string>();
      c.binary = resolve_binary(n["binary"].as<std::string>(), base, bin_dir);
      if (n["args"]) c.args = expand_all(n["args"].as<std::vector<std::string>>());
      if (n["config"]) c.config = (base / expand(n["config"].as<std::string>())).lexically_normal().string();
      if (n["set"]) c.sets = expand_all(n["set"].as<std::vector<std::string>>());
      if (n["env"]) c.env = n["env"].as<std::map<std::string, std::string>>();
      if (n["required"]) c.required = n["required"].as<bool>();
      if (n["max_restarts"]) c.max_restarts = n["max_restarts"].as<int>();
      c.watchdog_s = n["watchdog_s"] ? n["watchdog_s"].as<double>() : spec.watchdog_s;
      const std::string r = n["restart"] ? n["restart"].as<std::string>() : "never";
      if (r == "never") c.restart = RestartPolicy::Never;
      else if (r == "on-failure") c.restart = RestartPolicy::OnFailure;
      else if (r == "always") c.restart = RestartPolicy::Always;
      else return make_error(fmt::format("launch file {}: {}.restart: expected never, on-failure or always, got '{}'", path, where, r), 2);
    } catch (const YAML::Exception& e) {
      return make_error(fmt::format("launch file {}: {}: {} (line {})", path, where, e.msg, e.mark.line + 1), 2);
    }
    if (!(c.watchdog_s >= 0 && c.watchdog_s <= 3600)) {
      return make_error(fmt::format("launch file {}: {}.watchdog_s: expected seconds in [0, 3600], got {}", path, where, c.watchdog_s), 2);
    }
    if (!names.insert(c.name).second) {
      return make_error(fmt::format("launch file {}: component name '{}' appears twice", path, c.name), 2);
    }
    std::error_code ec;
    if (!c.config.empty() && !fs::exists(c.config, ec)) {
      return make_error(fmt::format("launch file {}: {}: config file {} does not exist", path, c.name, c.config), 2);
    }
    spec.components.push_back(std::move(c));
  }
  return spec;
}
}  // namespace

int run_launch(const LaunchSpec& spec) {
  if (pipe2(g_signal_pipe, O_CLOEXEC | O_NONBLOCK) != 0) return 1;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGCHLD, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  if (spec.shm_clean) clean_shm();

  std::vector<Child> children(spec.components.size());
  bool stopping = false;
  double stop_deadline = 0;
  bool killed = false;
  int exit_code = 0;

  auto begin_stop = [&](int sig) {
    if (stopping) return;
    stopping = true;
    stop_deadline = now_s() + spec.stop_timeout_s;
    for (auto& c : children) {
      c.next_start = 0;
      if (c.pid > 0) kill(c.pid, sig);
    }
  };

  auto schedule_or_finish = [&](Child& c) {
    const ComponentSpec& s = *c.spec;
    const int st = c.last_status;
    const bool failed = !(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    // Exit code 2 is a configuration error: restarting will not mend it.
    const bool config_error = WIFEXITED(st) && WEXITSTATUS(st) == 2;
    const bool want = !config_error && (s.restart == RestartPolicy::Always || (s.restart == RestartPolicy::OnFailure && failed));
    if (config_error && s.restart != RestartPolicy::Never && !stopping)
      fmt::print(stderr, "[launch] {} exited with a configuration error (code 2): not restarting it\n", s.name);
    if (!stopping && want && c.restarts < s.max_restarts) {
      // A process killed by a signal left its shared-memory ports behind:
      // remove them before it starts again (segments in use are kept), or
      // /dev/shm grows with every crash and a restarted process may match
      // a dead port and stay deaf (Fast DDS 2.9, eProsima/Fast-DDS#2811).
      if (spec.shm_clean && WIFSIGNALED(st)) clean_shm();
      const double delay = std::min(spec.backoff_max_s, spec.backoff_initial_s * std::pow(2.0, c.restarts));
      ++c.restarts;
      c.next_start = now_s() + delay;
      fmt::print("[launch] restarting {} in {:.1f} s (restart {} of {})\n", s.name, delay, c.restarts, s.max_restarts);
      return;
    }
    c.done = true;
    if (!stopping && failed && s.required) {
      fmt::print(stderr, "[launch] required component {} failed ({}); stopping everything\n", s.name,
                 describe_status(st));
      exit_code = 1;
      begin_stop(SIGTERM);
    }
  };

  for (std::size_t i = 0; i < children.size(); ++i) {
    children[i].spec = &spec.components[i];
    if (!start_child(children[i])) schedule_or_finish(children[i]);
  }
  std::fflush(stdout);

  for (;;) {
    std::vector<pollfd> pfds;
    pfds.push_back({g_signal_pipe[0], POLLIN, 0});
    for (auto& c : children) {
      if (c.out_fd >= 0) pfds.push_back({c.out_fd, POLLIN, 0});
      if (c.notify_fd >= 0) pfds.push_back({c.notify_fd, POLLIN, 0});
    }
    poll(pfds.data(), pfds.size(), 100);
    for (auto& c : children) read_notify(c);

    char sigs[32];
    ssize_t n;
    while ((n = read(g_signal_pipe[0], sigs, sizeof sigs)) > 0) {
      for (ssize_t i = 0; i < n; ++i) {
        if (sigs[i] == SIGINT || sigs[i] == SIGTERM) {
          if (!stopping) fmt::print("[launch] {} received, stopping components\n", sigs[i] == SIGINT ? "SIGINT" : "SIGTERM");
          begin_stop(SIGTERM);
        }
      }
    }
    for (auto& c : children) drain(c, false);

    int status = 0;
    pid_t pid;
    while ((pid = waitpid(-1, &status, WNOHANG)) > 0) {
      for (auto& c : children) {
        if (c.pid != pid) continue;
        drain(c, true);
        c.pid = -1;
        c.last_status = status;
        fmt::print("[launch] {} {}\n", c.spec->name, describe_status(status));
        schedule_or_finish(c);
      }
    }

    const double t = now_s();
    if (!stopping) {
      for (auto& c : children) {
        // The watchdog: a ready child that stopped petting is hung (or
        // stopped, or starved). SIGKILL: a stopped process takes no other.
        if (c.pid > 0 && c.ready && !c.watchdog_killed && c.spec->watchdog_s > 0 && t - c.last_pet > c.spec->watchdog_s) {
          fmt::print(stderr, "[launch] {} missed its watchdog: no pet for {:.1f} s (hung or stopped); SIGKILL\n", c.spec->name,
                     t - c.last_pet);
          kill(c.pid, SIGKILL);
          c.watchdog_killed = true;
        }
      }
      for (auto& c : children) {
        if (c.pid < 0 && !c.done && c.next_start > 0 && t >= c.next_start) {
          if (!start_child(c)) schedule_or_finish(c);
        }
      }
    } else if (!killed && t >= stop_deadline) {
      for (auto& c : children) {
        if (c.pid > 0) {
          fmt::print(stderr, "[launch] {} did not stop within {:.1f} s; SIGKILL\n", c.spec->name, spec.stop_timeout_s);
          kill(c.pid, SIGKILL);
        }
      }
      killed = true;
    }
    std::fflush(stdout);

    const bool any_alive = std::any_of(children.begin(), children.end(), [](const Child& c) {
      return c.pid > 0 || (!c.done && c.next_start > 0);
    });
    if (!any_alive) break;
  }
  for (auto& c : children) {
    drain(c, true);
    if (c.notify_fd >= 0) ::close(c.notify_fd);
  }
  if (!stopping) {
    // Everything ended by itself: fail if any required component failed.
    for (auto& c : children) {
      const bool ok = WIFEXITED(c.last_status) && WEXITSTATUS(c.last_status) == 0;
      if (!ok && c.spec->required) exit_code = 1;
    }
  }
  fmt::print("[launch] all components stopped\n");
  return exit_code;
}

}  // namespace engram::launch
