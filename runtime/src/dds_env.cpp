#include "engram/runtime/dds_env.hpp"

#include <fmt/core.h>

#include <cstdlib>

#include "engram/runtime/cli.hpp"
#include "engram/runtime/paths.hpp"

namespace engram::rt {

Result<DdsEnv> read_dds_env() {
  DdsEnv e;
  auto get = [](const char* name) -> const char* { return std::getenv(name); };
  if (const char* p = get("ENGRAM_DDS_PROFILE")) {
    if (!*p) return make_error("ENGRAM_DDS_PROFILE is set but empty: give a Fast DDS XML profile file, or unset it", 2);
    e.profile_file = p;
  } else {
    e.profile_file = data_file("config/dds/local.xml");
  }
  if (const char* d = get("ENGRAM_DOMAIN")) {
    const auto v = parse_integer(d, 0, 232);
    if (!v) return make_error(fmt::format("ENGRAM_DOMAIN must be a DDS domain id from 0 to 232, got '{}'", d), 2);
    e.domain = static_cast<int>(*v);
  }
  if (const char* s = get("ENGRAM_SECURITY_DIR")) e.security_dir = s;
  if (const char* i = get("ENGRAM_IDENTITY")) e.identity = i;
  return e;
}

DdsEnv dds_env_or_exit(const char* program) {
  auto e = read_dds_env();
  if (!e) {
    fmt::print(stderr, "{}: {}\n", program, e.error().message);
    std::exit(2);
  }
  return std::move(e).value();
}

void add_dds_keys(ConfigSchema& s, const DdsEnv& env, const std::string& identity, const std::string& identity_help) {
  s.add_string("dds.profile_file", env.profile_file, "Fast DDS XML profile file (env ENGRAM_DDS_PROFILE)");
  s.add_int("dds.domain", env.domain, 0, 232, "DDS domain id (env ENGRAM_DOMAIN)");
  s.add_string("dds.security_dir", env.security_dir,
               "DDS Security: folder from deploy/make-certs.sh (empty = off; env ENGRAM_SECURITY_DIR)");
  s.add_string("dds.identity", identity, identity_help);
}

}  // namespace engram::rt
