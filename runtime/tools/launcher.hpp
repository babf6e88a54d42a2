#pragma once
// engram-launch: runs the components a launch file lists as separate
// processes. Not real-time code.
#include <map>
#include <string>
#include <vector>

#include "engram/runtime/result.hpp"

namespace engram::launch {

enum class RestartPolicy { Never, OnFailure, Always };

struct ComponentSpec {
  std::string name;
  std::string binary;  // resolved path
  std::vector<std::string> args;
  std::string config;  // resolved path or empty
  std::vector<std::string> sets;
  std::map<std::string, std::string> env;
  RestartPolicy restart = RestartPolicy::Never;
  bool required = true;
  int max_restarts = 5;
  // As systemd's WatchdogSec: the child gets NOTIFY_SOCKET and
  // WATCHDOG_USEC; once it says READY=1, a gap of this long between its
  // WATCHDOG=1 pets (a hang, a SIGSTOP, a starved loop) gets it SIGKILL,
  // and its restart policy applies. 0: no watchdog.
  double watchdog_s = 0;
};

struct LaunchSpec {
  std::string name;
  bool shm_clean = true;
  double stop_timeout_s = 5.0;
  double backoff_initial_s = 0.5;
  double backoff_max_s = 8.0;
  double watchdog_s = 0;  // the default of each component's watchdog_s
  std::vector<ComponentSpec> components;
};

/// Parses and checks a launch file (errors have code 2). Relative paths are
/// taken from the launch file's folder; bare binary names are looked up in
/// `bin_dir` (the launch file's `bin_dir`, else the folder of engram-launch),
/// then on PATH.
Result<LaunchSpec> load_launch_file(const std::string& path, const std::string& self_dir);
/// The same from the file's text; `path` names it in messages and gives the
/// folder relative paths are taken from.
Result<LaunchSpec> load_launch_text(const std::string& text, const std::string& path, const std::string& self_dir);

/// Runs until every component has ended, a required one fails for good
/// (exit 1), or SIGINT/SIGTERM (children get SIGTERM, then SIGKILL after
/// stop_timeout_s; exit 0).
int run_launch(const LaunchSpec& spec);

}  // namespace engram::launch
