#pragma once
// The environment every engram program reads for DDS, read in one place
// with one rule: a bad value is an error naming the variable (exit 2), never
// a silent default.
//   ENGRAM_DDS_PROFILE   Fast DDS XML profile file (default config/dds/local.xml)
//   ENGRAM_DOMAIN        DDS domain id, an integer from 0 to 232 (default 0)
//   ENGRAM_SECURITY_DIR  DDS Security folder from deploy/make-certs.sh (empty: off)
//   ENGRAM_IDENTITY      DDS Security identity (default: the program's own)
//   ENGRAM_ROBOT         the robot's name (robot.name; default: this host's
//                        name for a component, the one robot found for a tool)
// Not real-time safe.
#include <cstdint>
#include <string>

#include "engram/runtime/config.hpp"
#include "engram/runtime/result.hpp"

namespace engram::rt {

struct DdsEnv {
  std::string profile_file;
  int domain = 0;
  std::string security_dir;
  std::string identity;  // empty: the program's default
  std::string robot;     // empty: not set (see add_dds_keys)
};

/// Not real-time safe. Empty when `name` can name a robot: 1 to 63
/// letters, digits and '_', a letter first (it is a DDS partition, a ROS 2
/// namespace and a file name); else what is wrong with it.
std::string robot_name_problem(const std::string& name);
/// Not real-time safe. This host's name as a robot name: its first label,
/// every other character made '_', an 'r' before a leading digit.
std::string host_robot_name();

/// Not real-time safe. The robot a component on this host is part of by
/// default: ENGRAM_ROBOT (env.robot), else host_robot_name().
inline std::string own_robot_name(const DdsEnv& env) { return env.robot.empty() ? host_robot_name() : env.robot; }

/// Whose keys add_dds_keys adds: a robot's component (robot.name defaults
/// to ENGRAM_ROBOT, else this host's name) or a tool that speaks to a robot
/// (robot.name defaults to ENGRAM_ROBOT, else empty: the one robot found).
enum class RobotRole : std::uint8_t { Component, Tool };

/// Not real-time safe. The four variables; an error (code 2) naming the
/// variable and what it needs when one is set to a bad value.
Result<DdsEnv> read_dds_env();
/// Not real-time safe. read_dds_env(), or its message after "PROGRAM: " on
/// stderr and exit 2.
DdsEnv dds_env_or_exit(const char* program);
/// Not real-time safe. The dds.profile_file, dds.domain and
/// dds.security_dir keys with their defaults from `env`, dds.identity
/// with default `identity` (a config key: ENGRAM_IDENTITY is for the tools
/// that take no config, see security_from_env), and robot.name (`role`).
void add_dds_keys(ConfigSchema& s, const DdsEnv& env, const std::string& identity, const std::string& identity_help,
                  RobotRole role);

}  // namespace engram::rt
