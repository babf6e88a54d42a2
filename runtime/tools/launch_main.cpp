// engram-launch FILE.yaml: starts the components a launch file lists.
#include <fmt/core.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "engram/version.hpp"
#include "launcher.hpp"

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--version") {
    fmt::print("engram-launch {}\n", engram::kVersion);
    return 0;
  }
  const bool help = argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h");
  if (argc < 2 || help) {
    fmt::print(help ? stdout : stderr,
               "Usage: engram-launch FILE.yaml [--set NAME:key=value]...\n\n"
               "Starts the components FILE lists as separate processes, prefixes their output\n"
               "with their names, restarts them by their restart policy (never | on-failure |\n"
               "always, with back-off), forwards SIGINT/SIGTERM, and exits non-zero if a\n"
               "required component cannot run. See deploy/local.yaml.\n"
               "--set NAME:key=value adds a setting to component NAME after the file's own\n"
               "(NAME * for every component), e.g. --set camera:camera.source=sim:WORLD.\n");
    return help ? 0 : 2;
  }
  std::vector<std::pair<std::string, std::string>> extra;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a != "--set" || i + 1 >= argc) {
      fmt::print(stderr, "engram-launch: unexpected argument '{}' (try --help)\n", a);
      return 2;
    }
    const std::string v = argv[++i];
    const auto colon = v.find(':'), eq = v.find('=');
    if (colon == std::string::npos || colon == 0 || eq == std::string::npos || eq < colon) {
      fmt::print(stderr, "engram-launch: --set takes NAME:key=value, got '{}'\n", v);
      return 2;
    }
    extra.emplace_back(v.substr(0, colon), v.substr(colon + 1));
  }
  std::error_code ec;
  auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  auto spec = engram::launch::load_launch_file(argv[1], ec ? "." : self.parent_path().string());
  if (!spec) {
    fmt::print(stderr, "engram-launch: {}\n", spec.error().message);
    return spec.error().code;
  }
  for (const auto& [name, kv] : extra) {
    bool found = false;
    for (auto& c : spec->components) {
      if (name == "*" || c.name == name) {
        c.sets.push_back(kv);
        found = true;
      }
    }
    if (!found) {
      fmt::print(stderr, "engram-launch: --set names component '{}', which {} does not list\n", name, argv[1]);
      return 2;
    }
  }
  return engram::launch::run_launch(*spec);
}
