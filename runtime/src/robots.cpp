#include "engram/runtime/robots.hpp"

#include <fmt/core.h>

#include <condition_variable>
#include <sstream>

#include "engram/runtime/clock.hpp"
#include "engram/runtime/dds_env.hpp"

namespace engram::rt {

std::string robot_participant_name(const std::string& robot, const std::string& program) { return robot + "/" + program; }

void RobotDirectory::on_participant_discovery(dds::DomainParticipant*,
                                              eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) {
  using Info = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
  const std::string name = info.info.m_participantName.to_string();
  std::ostringstream guid;
  guid << info.info.m_guid.guidPrefix;
  std::lock_guard<std::mutex> lock(mutex_);
  if (info.status == Info::DISCOVERED_PARTICIPANT || info.status == Info::CHANGED_QOS_PARTICIPANT) {
    const auto slash = name.find('/');
    if (slash == std::string::npos) return;  // a tool, or not engram
    const std::string robot = name.substr(0, slash);
    if (!robot_name_problem(robot).empty()) return;
    seen_[guid.str()] = {robot, name.substr(slash + 1)};
    first_seen_ns_.emplace(robot, monotonic_ns());
  } else {
    seen_.erase(guid.str());
  }
  changed_.notify_all();
}

std::vector<RobotSeen> RobotDirectory::robots_locked() const {
  std::map<std::string, RobotSeen> by;
  for (const auto& [g, rp] : seen_) {
    RobotSeen& r = by[rp.first];
    r.name = rp.first;
    r.programs.insert(rp.second);
  }
  std::vector<RobotSeen> out;
  for (auto& [n, r] : by) out.push_back(std::move(r));
  return out;
}

std::vector<RobotSeen> RobotDirectory::robots() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return robots_locked();
}

std::vector<RobotSeen> RobotDirectory::wait(const std::string& name, std::int64_t timeout_ns, std::int64_t settle_ns) const {
  const std::int64_t deadline = monotonic_ns() + timeout_ns;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    const std::int64_t now = monotonic_ns();
    auto rs = robots_locked();
    std::int64_t until = deadline;
    if (!name.empty()) {
      for (const auto& r : rs)
        if (r.name == name) return rs;
    } else if (!rs.empty()) {
      std::int64_t first = now;
      for (const auto& r : rs) first = std::min(first, first_seen_ns_.at(r.name));
      until = std::min(deadline, first + settle_ns);
    }
    if (now >= until) return rs;
    changed_.wait_for(lock, std::chrono::nanoseconds(std::min<std::int64_t>(until - now, 50'000'000)));
  }
}

std::string describe_robots(const std::vector<RobotSeen>& robots) {
  std::string s;
  for (const auto& r : robots) {
    if (!s.empty()) s += ", ";
    std::string progs;
    for (const auto& p : r.programs) progs += (progs.empty() ? "" : " ") + p;
    s += fmt::format("{} ({})", r.name, progs);
  }
  return s.empty() ? "none" : s;
}

Result<RobotChoice> choose_robot(const RobotDirectory& dir, const std::string& given, bool must_be_up,
                                 std::int64_t timeout_ns, int domain) {
  if (!given.empty()) {
    if (const std::string why = robot_name_problem(given); !why.empty()) return make_error(why, 2);
    if (!must_be_up) return RobotChoice{given, {}};
    const auto rs = dir.wait(given, timeout_ns);
    for (const auto& r : rs)
      if (r.name == given) return RobotChoice{given, {}};
    return make_error(fmt::format("no robot '{}' on DDS domain {} (robots there: {})", given, domain, describe_robots(rs)), 2);
  }
  const auto rs = dir.wait({}, timeout_ns, 500'000'000);
  if (rs.size() == 1) return RobotChoice{rs[0].name, {}};
  if (rs.size() > 1)
    return make_error(fmt::format("{} robots on DDS domain {}: {}; name one with --robot NAME (or ENGRAM_ROBOT)",
                                  rs.size(), domain, describe_robots(rs)),
                      2);
  const std::string host = host_robot_name();
  return RobotChoice{host, fmt::format("no robot seen on DDS domain {} yet; speaking to this host's robot '{}' (name one "
                                       "with --robot NAME)",
                                       domain, host)};
}

Result<Participant> tool_participant(const std::string& xml_file, const std::string& profile, const std::string& program,
                                     int domain, const SecurityConfig& security, const std::string& given) {
  RobotDirectory dir;
  auto p = Participant::create(xml_file, profile, program, domain, security, {}, &dir);
  if (!p) return p;
  auto robot = choose_robot(dir, given, false, 2'000'000'000, domain);
  p->raw()->set_listener(nullptr);  // the directory goes with this scope
  if (!robot) return robot.error();
  if (!robot->note.empty()) fmt::print(stderr, "{}: {}\n", program, robot->note);
  if (auto st = p->set_robot(robot->name); !st) return st.error();
  return p;
}

}  // namespace engram::rt
