#pragma once
// engram-console's commands and argument checks (console_commands.cpp).
// Not real-time safe: a command-line tool.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <functional>

#include "engram/runtime/dds.hpp"
#include "engram/runtime/robots.hpp"

namespace engram::console {

extern const char* const kUsage;

/// A command's return when no robot component matched its writer within
/// kMatchWaitS: main() tries once more with a new participant (with DDS
/// Security, Fast DDS 2.9.1 can leave a first match silent), then exits 1.
inline constexpr int kNobodyListening = 75;
inline constexpr double kMatchWaitS = 8.0;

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
/// Makes a participant in a robot's partition (the console's profile and security).
using ParticipantFor = std::function<Result<rt::Participant>(const std::string& robot)>;
/// map copy --from A --to B: A's memory and chain (or map) to B, chunked,
/// checksummed, resuming what B already has; B's components save them and
/// start again with them. 0 done, 1 refused or stopped, 2 a bad argument.
int cmd_map_copy(const rt::RobotDirectory& dir, const ParticipantFor& participant_for, int domain, const Opts& o);
/// The robots on the domain, each with its components, health, mode, goal
/// and last command age. Exit 0 (also with none: an empty list), 1 when one
/// cannot be read.
int cmd_robots(const rt::RobotDirectory& dir, const ParticipantFor& participant_for, int domain, const Opts& o);

}  // namespace engram::console
