// engram-launch FILE.yaml: starts the components a launch file lists.
#include <fmt/core.h>
#include <unistd.h>

#include <filesystem>

#include "engram/version.hpp"
#include "launcher.hpp"

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--version") {
    fmt::print("engram-launch {}\n", engram::kVersion);
    return 0;
  }
  if (argc != 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    fmt::print(argc == 2 ? stdout : stderr,
               "Usage: engram-launch FILE.yaml\n\n"
               "Starts the components FILE lists as separate processes, prefixes their output\n"
               "with their names, restarts them by their restart policy (never | on-failure |\n"
               "always, with back-off), forwards SIGINT/SIGTERM, and exits non-zero if a\n"
               "required component cannot run. See deploy/local.yaml.\n");
    return argc == 2 ? 0 : 2;
  }
  std::error_code ec;
  auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  auto spec = engram::launch::load_launch_file(argv[1], ec ? "." : self.parent_path().string());
  if (!spec) {
    fmt::print(stderr, "engram-launch: {}\n", spec.error().message);
    return spec.error().code;
  }
  return engram::launch::run_launch(*spec);
}
