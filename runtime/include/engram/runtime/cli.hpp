#pragma once
// The command line every engram binary shares:
//   --config FILE, --set key=value (repeatable), --help, --version
// plus whatever positional arguments a tool takes. Not real-time safe.
#include <optional>
#include <string>
#include <vector>

#include "engram/runtime/config.hpp"
#include "engram/runtime/result.hpp"

namespace engram {

struct CliArgs {
  std::string config_file;
  std::vector<std::string> sets;
  std::vector<std::string> positional;
  bool help = false;
  bool help_keys = false;  // --help-keys: every key as a Markdown table
  bool version = false;
};

/// Errors have code 2.
Result<CliArgs> parse_cli(int argc, char** argv);

/// Parses the command line and the config for a binary. On --help (the keys
/// that apply with the config given), --help-keys (every key, as a Markdown
/// table) or --version prints and exits 0; on a bad command line or config prints the message
/// and exits 2.
Config load_config_or_exit(const ConfigSchema& schema, int argc, char** argv, const char* name,
                           const char* summary, CliArgs* args_out = nullptr);

/// A number in [lo, hi], or nothing: not a number, trailing text, leading
/// space, not finite or out of range (std::stod and atoi accept or abort on
/// what this refuses). For command-line values and environment variables.
std::optional<double> parse_number(const std::string& text, double lo, double hi);
/// The same for an integer (no fraction, no exponent).
std::optional<long> parse_integer(const std::string& text, long lo, long hi);

}  // namespace engram
