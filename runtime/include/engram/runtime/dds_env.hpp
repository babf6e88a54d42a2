#pragma once
// The environment every engram program reads for DDS, read in one place
// with one rule: a bad value is an error naming the variable (exit 2), never
// a silent default.
//   ENGRAM_DDS_PROFILE   Fast DDS XML profile file (default config/dds/local.xml)
//   ENGRAM_DOMAIN        DDS domain id, an integer from 0 to 232 (default 0)
//   ENGRAM_SECURITY_DIR  DDS Security folder from deploy/make-certs.sh (empty: off)
//   ENGRAM_IDENTITY      DDS Security identity (default: the program's own)
// Not real-time safe.
#include <string>

#include "engram/runtime/config.hpp"
#include "engram/runtime/result.hpp"

namespace engram::rt {

struct DdsEnv {
  std::string profile_file;
  int domain = 0;
  std::string security_dir;
  std::string identity;  // empty: the program's default
};

/// Not real-time safe. The four variables; an error (code 2) naming the
/// variable and what it needs when one is set to a bad value.
Result<DdsEnv> read_dds_env();
/// Not real-time safe. read_dds_env(), or its message after "PROGRAM: " on
/// stderr and exit 2.
DdsEnv dds_env_or_exit(const char* program);
/// Not real-time safe. The dds.profile_file, dds.domain and
/// dds.security_dir keys with their defaults from `env`, and dds.identity
/// with default `identity` (a config key: ENGRAM_IDENTITY is for the tools
/// that take no config, see security_from_env).
void add_dds_keys(ConfigSchema& s, const DdsEnv& env, const std::string& identity, const std::string& identity_help);

}  // namespace engram::rt
