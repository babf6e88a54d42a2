// engram-console: the operator's command line.
//   engram-console goal --image FILE | --node N | --here | --clear
//   engram-console drive ACTION [--seconds S] [--rate HZ]  (hold-to-move, then stop)
//   engram-console override ACTION [--wait]  (forward, spin_left, spin_right, back, stop; --wait: confirm, round trip)
//   engram-console locate --node N          (answer "where am I": the robot is at node N)
//   engram-console mode idle|explore|seek|teleop [--learn on|off]
//   engram-console watch [--json] [--seconds S]
//   engram-console status [--json] [--timeout S]
//   engram-console robots [--json] [--timeout S]
//   engram-console map copy --from A --to B
// Common: --robot NAME, --profile FILE, --domain N. Bad arguments, unknown actions and
// unreadable images exit with code 2.
#include <fmt/core.h>

#include <cstdlib>
#include <set>

#include "console_commands.hpp"
#include "engram/runtime/cli.hpp"
#include "engram/runtime/dds_env.hpp"
#include "engram/components/goal_image.hpp"
#include "engram/planner/wire.hpp"
#include "engram/runtime/paths.hpp"
#include "engram/runtime/robots.hpp"
#include "engram/runtime/security.hpp"
#include "engram/version.hpp"

using namespace engram;
using namespace engram::console;


int main(int argc, char** argv) {
  if (argc < 2) return usage_error("no command");
  Opts o;
  o.cmd = argv[1];
  if (o.cmd == "--help" || o.cmd == "-h") {
    fmt::print("{}", kUsage);
    return 0;
  }
  if (o.cmd == "--version") {
    fmt::print("engram-console {}\n", kVersion);
    return 0;
  }
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") o.json = true;
    else if (a == "--here" || a == "--clear" || a == "--wait") o.kv[a.substr(2)] = "1";
    else if (a.rfind("--", 0) == 0) {
      if (i + 1 >= argc) return usage_error(a + " needs a value");
      o.kv[a.substr(2)] = argv[++i];
    } else o.pos.push_back(a);
  }
  static const std::set<std::string> known{"image", "node", "here", "clear", "learn", "seconds", "timeout", "profile", "domain",
                                            "security-dir", "identity", "wait", "rate", "robot", "from", "to", "chunks", "flip-byte"};
  for (const auto& [k, v] : o.kv)
    if (!known.count(k)) return usage_error("unknown option --" + k);
  if (const auto bad = check_numbers(o)) return usage_error(*bad);
  const auto env = rt::read_dds_env();
  if (!env) return usage_error(env.error().message);
  const std::string profile = o.kv.count("profile") ? o.kv.at("profile") : env.value().profile_file;
  const int domain = o.kv.count("domain") ? static_cast<int>(num_arg(o, "domain", 0)) : env.value().domain;
  if (o.cmd != "goal" && o.cmd != "override" && o.cmd != "drive" && o.cmd != "mode" && o.cmd != "watch" &&
      o.cmd != "status" && o.cmd != "locate" && o.cmd != "robots" && o.cmd != "map")
    return usage_error("unknown command '" + o.cmd + "'");
  // Check what can be checked before joining the network.
  if ((o.cmd == "override" || o.cmd == "drive") && o.pos.size() == 1) {
    planner::Action a;
    if (!planner::parse_action(o.pos[0], a)) {
      fmt::print(stderr, "engram-console: unknown action '{}' (forward, spin_left, spin_right, back, stop)\n", o.pos[0]);
      return 2;
    }
  }
  if (o.cmd == "locate" && (!o.kv.count("node") || node_arg(o) < 0))
    return usage_error(o.kv.count("node") ? "--node needs a node number, got '" + o.kv.at("node") + "'" : "locate needs --node N");
  if (o.cmd == "goal" && o.kv.count("image")) {
    // Checked before joining DDS, so a bad file fails fast.
    if (auto img = components::load_goal_image(o.kv.at("image")); !img) {
      fmt::print(stderr, "engram-console: {}\n", img.error().message);
      return 2;
    }
  }
  const std::string given = o.kv.count("robot") ? o.kv.at("robot") : env.value().robot;
  if (!given.empty()) {
    if (const std::string why = rt::robot_name_problem(given); !why.empty()) return usage_error("--robot: " + why);
  }
  int rc = 1;
  {
    rt::SecurityConfig sec = rt::security_from_env(env.value(), "console");
    if (o.kv.count("security-dir")) sec.dir = o.kv.at("security-dir");
    if (o.kv.count("identity")) sec.identity = o.kv.at("identity");
    // The short-lived tools' profile (UDP only; config/dds/local.xml says
    // why), or the components' one in a profile file that has no such entry.
    auto make = [&](const std::string& robot, rt::RobotDirectory* dir) {
      auto p = rt::Participant::create(profile, "engram_tool", "engram-console", domain, sec, robot, dir);
      if (!p && p.error().message.find("'engram_tool' not found") != std::string::npos)
        p = rt::Participant::create(profile, "engram_local", "engram-console", domain, sec, robot, dir);
      return p;
    };
    for (int attempt = 1;; ++attempt) {
      rt::RobotDirectory dir;  // outlives the participant that reports to it
      auto p = make({}, &dir);
      if (!p) {
        fmt::print(stderr, "engram-console: {}\n", p.error().message);
        return 1;
      }
      if (o.cmd == "robots") return cmd_robots(dir, [&](const std::string& r) { return make(r, nullptr); }, domain, o);
      if (o.cmd == "map") return cmd_map_copy(dir, [&](const std::string& r) { return make(r, nullptr); }, domain, o);
      // The robot: the one named (it must be up), else the one on the domain.
      auto robot = rt::choose_robot(dir, given, true, 2'000'000'000, domain);
      if (!robot) {
        fmt::print(stderr, "engram-console: {}\n", robot.error().message);
        return 2;
      }
      if (!robot->note.empty()) fmt::print(stderr, "engram-console: {}\n", robot->note);
      if (auto st = p->set_robot(robot->name); !st) {
        fmt::print(stderr, "engram-console: {}\n", st.error().message);
        return 1;
      }
      // The commands that wait for a robot component to match their writer
      // say kNobodyListening when none did: once more, on a new participant.
      if (o.cmd == "goal") rc = cmd_goal(*p, o);
      else if (o.cmd == "override") rc = cmd_override(*p, o);
      else if (o.cmd == "drive") rc = cmd_drive(*p, o);
      else if (o.cmd == "mode") rc = cmd_mode(*p, o);
      else if (o.cmd == "watch") rc = cmd_watch(*p, o);
      else if (o.cmd == "locate") rc = cmd_locate(*p, o);
      else rc = cmd_status(*p, o);
      if (rc != kNobodyListening) break;
      if (attempt == 2) {
        rc = 1;
        break;
      }
      fmt::print(stderr, "engram-console: trying once more, with a new DDS participant\n");
    }
  }  // DDS entities go before main returns
  return rc;
}
