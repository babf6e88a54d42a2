#pragma once
// engram-console's commands and argument checks (console_commands.cpp).
// Not real-time safe: a command-line tool.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engram/runtime/dds.hpp"

namespace engram::console {

extern const char* const kUsage;

struct Opts {
  std::string cmd;
  std::vector<std::string> pos;
  std::map<std::string, std::string> kv;
  bool json = false;
};

/// Prints the message and the usage; returns 2.
int usage_error(const std::string& msg);
/// --NAME as a number (checked by check_numbers), or `def`.
double num_arg(const Opts& o, const char* name, double def);
/// What is wrong with the numeric options, if anything.
std::optional<std::string> check_numbers(const Opts& o);
/// --node as a node number, or -1.
long node_arg(const Opts& o);

int cmd_goal(rt::Participant& p, const Opts& o);
int cmd_locate(rt::Participant& p, const Opts& o);
int cmd_override(rt::Participant& p, const Opts& o);
int cmd_drive(rt::Participant& p, const Opts& o);
int cmd_mode(rt::Participant& p, const Opts& o);
int cmd_watch(rt::Participant& p, const Opts& o);
int cmd_status(rt::Participant& p, const Opts& o);

}  // namespace engram::console
