#include "engram/runtime/cli.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>

#include <fmt/core.h>

#include <cstdlib>
#include <cstring>

#include "engram/runtime/dds_env.hpp"
#include "engram/version.hpp"

namespace engram {

Result<CliArgs> parse_cli(int argc, char** argv) {
  CliArgs a;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](const char* flag) -> Result<std::string> {
      if (i + 1 >= argc) return make_error(fmt::format("{} needs a value", flag), 2);
      return std::string(argv[++i]);
    };
    if (arg == "--help" || arg == "-h") {
      a.help = true;
    } else if (arg == "--help-keys") {
      a.help_keys = true;
    } else if (arg == "--version") {
      a.version = true;
    } else if (arg == "--config") {
      auto v = value("--config");
      if (!v) return v.error();
      a.config_file = *v;
    } else if (arg.rfind("--config=", 0) == 0) {
      a.config_file = arg.substr(9);
    } else if (arg == "--set") {
      auto v = value("--set");
      if (!v) return v.error();
      a.sets.push_back(*v);
    } else if (arg.rfind("--set=", 0) == 0) {
      a.sets.push_back(arg.substr(6));
    } else if (arg == "--robot") {  // the same as --set robot.name=NAME
      auto v = value("--robot");
      if (!v) return v.error();
      a.sets.push_back("robot.name=" + *v);
    } else {
      a.positional.push_back(arg);
    }
  }
  return a;
}

Config load_config_or_exit(const ConfigSchema& schema, int argc, char** argv, const char* name, const char* summary,
                           CliArgs* args_out) {
  auto args = parse_cli(argc, argv);
  if (!args) {
    fmt::print(stderr, "{}: {}\nTry '{} --help'.\n", name, args.error().message, name);
    std::exit(2);
  }
  if (args->version) {
    fmt::print("{} {}\n", name, kVersion);
    std::exit(0);
  }
  if (args->help_keys) {
    fmt::print("{}", schema.reference(kSourceDir));
    std::exit(0);
  }
  if (args->help) {
    // The keys of the kinds the config chooses (the defaults' when it does not load).
    auto given = load_config(schema, args->config_file, args->sets);
    const ConfigSchema shown = given ? resolve_kinds(schema, given.value()) : schema.chosen({});
    fmt::print("{} - {}\n\nUsage: {} [--config FILE] [--set key=value]...{} [--help] [--help-keys] [--version]\n\nConfig "
               "keys:\n{}",
               name, summary, name, schema.find("robot.name") ? " [--robot NAME]" : "", shown.describe());
    std::exit(0);
  }
  auto cfg = load_config(schema, args->config_file, args->sets);
  if (!cfg) {
    fmt::print(stderr, "{}: {}\n", name, cfg.error().message);
    std::exit(2);
  }
  if (schema.find("robot.name") && !cfg->get_string("robot.name").empty()) {
    if (const std::string why = rt::robot_name_problem(cfg->get_string("robot.name")); !why.empty()) {
      fmt::print(stderr, "{}: robot.name: {}\n", name, why);
      std::exit(2);
    }
  }
  if (args_out) *args_out = *args;
  return std::move(cfg).value();
}

std::optional<double> parse_number(const std::string& text, double lo, double hi) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(v) || v < lo || v > hi) return std::nullopt;
  return v;
}

std::optional<long> parse_integer(const std::string& text, long lo, long hi) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (errno != 0 || end != text.c_str() + text.size() || v < lo || v > hi) return std::nullopt;
  return v;
}

}  // namespace engram
