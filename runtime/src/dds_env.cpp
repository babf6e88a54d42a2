#include "engram/runtime/dds_env.hpp"

#include <fmt/core.h>

#include <unistd.h>

#include <cctype>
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
  if (const char* r = get("ENGRAM_ROBOT")) {
    if (const std::string why = robot_name_problem(r); !why.empty()) return make_error("ENGRAM_ROBOT: " + why, 2);
    e.robot = r;
  }
  return e;
}

std::string robot_name_problem(const std::string& name) {
  if (name.empty()) return "a robot's name cannot be empty";
  if (name.size() > 63) return fmt::format("robot name '{}' is longer than 63 characters", name);
  if (!std::isalpha(static_cast<unsigned char>(name[0])))
    return fmt::format("robot name '{}' must start with a letter", name);
  for (const char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_')
      return fmt::format("robot name '{}' may hold only letters, digits and '_' (it is a DDS partition and a ROS 2 "
                         "namespace), not '{}'",
                         name, c);
  return {};
}

std::string host_robot_name() {
  char buf[256] = {};
  std::string h = gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string();
  h = h.substr(0, h.find('.'));
  if (h.empty()) h = "robot";
  for (char& c : h)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  if (!std::isalpha(static_cast<unsigned char>(h[0]))) h.insert(h.begin(), 'r');
  return h.substr(0, 63);
}

DdsEnv dds_env_or_exit(const char* program) {
  auto e = read_dds_env();
  if (!e) {
    fmt::print(stderr, "{}: {}\n", program, e.error().message);
    std::exit(2);
  }
  return std::move(e).value();
}

void add_dds_keys(ConfigSchema& s, const DdsEnv& env, const std::string& identity, const std::string& identity_help,
                  RobotRole role) {
  s.add_string("dds.profile_file", env.profile_file, "Fast DDS XML profile file (env ENGRAM_DDS_PROFILE)");
  s.add_int("dds.domain", env.domain, 0, 232, "DDS domain id (env ENGRAM_DOMAIN)");
  s.add_string("dds.security_dir", env.security_dir,
               "DDS Security: folder from deploy/make-certs.sh (empty = off; env ENGRAM_SECURITY_DIR)");
  s.add_string("dds.identity", identity, identity_help);
  if (role == RobotRole::Component) {
    s.add_string("robot.name", own_robot_name(env),
                 "this robot's name: its topics are in the DDS partition of that name, so robots on one domain never "
                 "match (env ENGRAM_ROBOT; default: this host's name)");
    if (env.robot.empty()) s.reference_default("robot.name", "this host's name");
  } else {
    s.add_string("robot.name", env.robot,
                 "the robot to speak to (env ENGRAM_ROBOT; empty = the one robot on the domain; several: they are "
                 "listed and the program exits 2)");
  }
}

}  // namespace engram::rt
