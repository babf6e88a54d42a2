#include "demo_operator.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

#include "engram/planner/wire.hpp"
#include "engram/runtime/cli.hpp"
#include "engram/runtime/dds_env.hpp"
#include "engram/runtime/link_health.hpp"
#include "engram/runtime/robots.hpp"
#include "engram/runtime/paths.hpp"
#include "engram/runtime/topics.hpp"

namespace engram::demo {

using Clock = std::chrono::steady_clock;
volatile std::sig_atomic_t g_stop = 0;

namespace {
const std::vector<std::string> kComponents{"camera", "clustering", "planner", "actuator"};
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}
}  // namespace

struct DemoOperator::Net {
  rt::Participant part;
  rt::Writer<msg::ModeRequest> mode;
  rt::Writer<msg::Goal> goal;
  rt::Writer<msg::Override> override_;
  rt::Reader<msg::ActionCommand> commands;
  rt::Reader<msg::HelpRequest> help;
  rt::Reader<msg::SimPose> pose;
  rt::Reader<msg::GoalNode> goal_nodes;
  std::map<std::string, std::unique_ptr<rt::Reader<msg::Health>>> health;
  // Its links heal as a component's do (engram/runtime/link_health.hpp),
  // from a thread of its own; a tool recreates a silent reader again rather
  // than exiting.
  rt::LinkHealer healer;
  std::atomic<bool> heal_run{true};
  rt::Wakeup heal_wake;
  std::thread heal_thread;
  void start_healing() {
    healer.open(part, "demo_operator", rt::LinkHealer::Options{true, 3.0, 3, false}, "engram-demo-operator");
    heal_thread = std::thread([this] {
      std::string why;
      while (heal_run.load()) {
        healer.check(rt::monotonic_ns(), why);
        heal_wake.wait_for(1'000'000'000);
      }
    });
  }
  ~Net() {
    heal_run.store(false);
    heal_wake.post();
    if (heal_thread.joinable()) heal_thread.join();
    healer.close();
  }
};

ConfigSchema demo_schema() {
  ConfigSchema schema;
  schema.add_string("world", rt::data_file("config/worlds/default.yaml"), "the world the robot is in");
  schema.add_int("train_steps", 3000, 0, 10'000'000, "exploration steps before the goals");
  schema.add_int("goals", 10, 0, 100'000, "goal images to show");
  schema.add_int("seed", 1, 0, 2'000'000'000, "seed of the goals");
  schema.add_double("step_limit", 4.0, 1.0, 100.0, "a goal fails after this many times the optimal steps");
  schema.add_double("goal_timeout_s", 60.0, 1.0, 3600.0, "a goal fails after this long");
  schema.add_string("report", "", "write the summary as JSON to this file");
  schema.add_string("unreachable", "", "x,y,heading: show one goal from this closed-off pose and expect a help request");
  rt::add_dds_keys(schema, rt::dds_env_or_exit("engram-demo-operator"), "console",
                   "DDS Security identity (an operator's: console)", rt::RobotRole::Tool);
  sim::add_sim_schema(schema);
  return schema;
}

DemoOperator::DemoOperator(const Config& cfg, const sim::World& world)
    : cfg_(cfg),
      world_(world),
      kc_(sim::kinematics_config_from(cfg)),
      kin_(world, kc_),
      paths_(world, kin_),
      renderer_(world, kc_.headings, sim::render_config_from(cfg)),
      rng_(static_cast<std::uint64_t>(cfg.get_int("seed"))) {}

int DemoOperator::connect() {
  auto p = rt::tool_participant(cfg_.get_string("dds.profile_file"), "engram_local", "engram-demo-operator",
                                static_cast<int>(cfg_.get_int("dds.domain")),
                                rt::SecurityConfig{cfg_.get_string("dds.security_dir"), cfg_.get_string("dds.identity")},
                                cfg_.get_string("robot.name"));
  if (!p) {
    fmt::print(stderr, "engram-demo-operator: {}\n", p.error().message);
    return 1;
  }
  net_ = std::make_shared<Net>();
  Net& net = *net_;
  net.part = std::move(p).value();
  Status st;
  if (!(st = net.mode.open(net.part, rt::topics::kMode)) || !(st = net.goal.open(net.part, rt::topics::kGoal)) ||
      !(st = net.override_.open(net.part, rt::topics::kOverride)) ||
      !(st = net.commands.open(net.part, rt::topics::kCommand, rt::Delivery::Queue, 1024)) ||
      !(st = net.help.open(net.part, rt::topics::kHelp, rt::Delivery::Queue, 64)) ||
      !(st = net.pose.open(net.part, rt::topics::kSimPose, rt::Delivery::Latest)) ||
      !(st = net.goal_nodes.open(net.part, rt::topics::kGoalNode, rt::Delivery::Queue, 16))) {
    fmt::print(stderr, "engram-demo-operator: {}\n", st.error().message);
    return 1;
  }
  for (const auto& c : kComponents) {
    net.health[c] = std::make_unique<rt::Reader<msg::Health>>();
    (void)net.health[c]->open(net.part, "health/" + c, rt::QosPreset::Status, rt::Delivery::Latest);
  }
  net.start_healing();
  fmt::print("operator: waiting for the components...\n");
  std::fflush(stdout);
  const auto t_wait = Clock::now();
  std::map<std::string, bool> seen;
  while (!g_stop && seen.size() < kComponents.size() && Clock::now() - t_wait < std::chrono::seconds(30)) {
    for (auto& [name, r] : net.health)
      if (r->read_latest() != rt::ReadStatus::NoData) seen[name] = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (seen.size() < kComponents.size()) {
    for (const auto& c : kComponents)
      if (!seen.count(c)) fmt::print(stderr, "engram-demo-operator: engram-{} did not come up within 30 s\n", c);
    return 1;
  }
  while (!g_stop && (net.mode.matched() == 0 || net.goal.matched() == 0 || net.override_.matched() == 0))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return 0;
}

void DemoOperator::send_mode(std::uint32_t mode) {
  msg::ModeRequest r;
  r.seq(static_cast<std::uint64_t>(rt::realtime_ns()));
  r.mode(static_cast<msg::Mode>(mode));
  r.learning(true);
  net_->mode.write(r);
}

bool DemoOperator::current_pose(sim::Pose& out) {
  if (net_->pose.read_latest() == rt::ReadStatus::NoData) return false;
  const auto& sp = net_->pose.latest();
  out = sim::Pose{sp.x(), sp.y(), sp.heading()};
  return true;
}

void DemoOperator::drain_commands(long& motions, bool& reached, std::uint64_t goal_seq) {
  while (msg::ActionCommand* c = net_->commands.front()) {
    if (c->action() != msg::ACTION_STOP) ++motions;
    reached = reached || (c->goal_reached() && c->goal_seq() == goal_seq);
    net_->commands.pop();
  }
}

int DemoOperator::train() {
  const long train = cfg_.get_int("train_steps");
  fmt::print("operator: exploring for {} steps\n", train);
  std::fflush(stdout);
  send_mode(msg::MODE_EXPLORE);
  bool dummy = false;
  const auto t_train = Clock::now();
  long last_print = 0, progress_steps = -1;
  auto progress_at = Clock::now(), resent_at = progress_at;
  while (!g_stop && sum_.train_steps < train) {
    net_->commands.wait(100'000'000);
    drain_commands(sum_.train_steps, dummy);
    if (sum_.train_steps - last_print >= std::max(1L, train / 10)) {
      last_print = sum_.train_steps;
      fmt::print("operator: explored {} / {} steps ({:.0f} steps/s)\n", sum_.train_steps, train,
                 static_cast<double>(sum_.train_steps) / std::chrono::duration<double>(Clock::now() - t_train).count());
      std::fflush(stdout);
    }
    // No new step for 30 s: the planner is not exploring (or its commands do not arrive).
    if (sum_.train_steps != progress_steps) {
      progress_steps = sum_.train_steps;
      progress_at = Clock::now();
      resent_at = progress_at;
    } else if (Clock::now() - resent_at > std::chrono::seconds(5) && Clock::now() - progress_at < std::chrono::seconds(30)) {
      // The mode may not have arrived: with DDS Security a writer's first
      // match can stay silent. Make the writer anew and say it again.
      resent_at = Clock::now();
      fmt::print(stderr, "engram-demo-operator: no exploring step for 5 s; making the hri/mode writer anew and sending the mode again\n");
      net_->mode.close();
      if (auto st = net_->mode.open(net_->part, rt::topics::kMode); !st) {
        fmt::print(stderr, "engram-demo-operator: {}\n", st.error().message);
        return 1;
      }
      for (int i = 0; i < 150 && net_->mode.matched() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      send_mode(msg::MODE_EXPLORE);
    } else if (Clock::now() - progress_at > std::chrono::seconds(30)) {
      fmt::print(stderr, "engram-demo-operator: training made no progress for 30 s ({} of {} steps; no commands from engram-planner)\n",
                 sum_.train_steps, train);
      return 1;
    }
  }
  return 0;
}

std::optional<DemoOperator::GoalAnswer> DemoOperator::show_goal(const sim::Pose& g) {
  const cv::Mat& img = renderer_.render(g, 0);
  msg::Goal goal;
  goal.goal_seq(static_cast<std::uint64_t>(rt::realtime_ns()));
  goal.kind(msg::GOAL_IMAGE);
  goal.width(static_cast<std::uint32_t>(img.cols));
  goal.height(static_cast<std::uint32_t>(img.rows));
  goal.encoding(msg::RGB8);
  goal.image().assign(img.data, img.data + img.total() * 3);
  net_->goal.write(goal);
  const auto end = Clock::now() + std::chrono::seconds(5);
  while (Clock::now() < end) {
    net_->goal_nodes.wait(100'000'000);
    while (msg::GoalNode* a = net_->goal_nodes.front()) {
      const bool ours = a->goal_seq() == goal.goal_seq();
      const GoalAnswer answer{a->valid(), a->unknown_place(), a->node(), a->goal_seq()};
      net_->goal_nodes.pop();
      if (ours) return answer;
    }
  }
  return std::nullopt;
}

int DemoOperator::unreachable_goal(const sim::Pose& g) {
  while (net_->help.front()) net_->help.pop();
  send_mode(msg::MODE_SEEK);
  auto gn = show_goal(g);
  fmt::print("operator: showed a goal from the closed-off pose ({}, {}, {}): {}\n", g.x, g.y, g.heading,
             !gn ? "no answer" : gn->unknown_place ? "an unknown place" : fmt::format("node {}", gn->node));
  const auto end = Clock::now() + std::chrono::seconds(10);
  bool asked = false;
  while (!asked && Clock::now() < end) {
    net_->help.wait(100'000'000);
    if (msg::HelpRequest* h = net_->help.front()) {
      fmt::print("operator: the robot asks for help: {}\n", components::help_name(h->reason()));
      ++sum_.help[components::help_name(h->reason())];
      asked = true;
      net_->help.pop();
    }
  }
  send_mode(msg::MODE_IDLE);
  sum_.completed = asked;
  fmt::print("{}\n", asked ? "UNREACHABLE-GOAL-HELP ok" : "UNREACHABLE-GOAL-HELP missing");
  return asked ? 0 : 1;
}

int DemoOperator::seek_goals() {
  // Let the last exploration step finish before the first goal, so that no
  // step of training is counted against a goal.
  send_mode(msg::MODE_IDLE);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const int goals = static_cast<int>(cfg_.get_int("goals"));
  send_mode(msg::MODE_SEEK);
  for (int k = 0; k < goals && !g_stop; ++k) {
    sim::Pose here;
    if (!current_pose(here)) {
      fmt::print(stderr, "engram-demo-operator: no sim/pose from engram-actuator\n");
      return 1;
    }
    const auto reach = paths_.reachable_from(here);
    sim::Pose goal;
    int optimal = 0;
    do {
      goal = reach[std::uniform_int_distribution<std::size_t>(0, reach.size() - 1)(rng_)];
      optimal = paths_.distance(here, goal);
    } while (optimal <= 0);
    while (net_->commands.front()) net_->commands.pop();
    while (net_->help.front()) net_->help.pop();
    auto gn = show_goal(goal);
    ++sum_.goals;
    if (!gn || !gn->valid) {
      ++sum_.unknown;
      fmt::print("goal {:>2}: ({}, {}, {}) not recognised by the memory\n", k + 1, goal.x, goal.y, goal.heading);
      continue;
    }
    long steps = 0;
    bool reached_node = false, success = false;
    int helps = 0, overrides = 0;
    const auto limit = static_cast<long>(std::ceil(cfg_.get_double("step_limit") * optimal));
    const auto deadline = Clock::now() + std::chrono::duration<double>(cfg_.get_double("goal_timeout_s"));
    while (!g_stop && Clock::now() < deadline && steps < limit) {
      net_->commands.wait(20'000'000);
      drain_commands(steps, reached_node, gn->goal_seq);
      sim::Pose now;
      if (current_pose(now) && now == goal) {
        success = true;
        break;
      }
      if (reached_node) break;  // the robot believes it is there and stops
      while (msg::HelpRequest* h = net_->help.front()) {
        ++sum_.help[components::help_name(h->reason())];
        ++helps;
        net_->help.pop();
        // Answer as a person would: one override with the right action.
        paths_.set_goal(goal);
        msg::Override o;
        o.seq(static_cast<std::uint64_t>(rt::realtime_ns()));
        o.action(components::to_msg(paths_.best_action(now)));
        net_->override_.write(o);
        ++overrides;
        ++sum_.overrides;
      }
    }
    // A last look: the pose may have arrived with the final command.
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    sim::Pose end_pose;
    if (!success && current_pose(end_pose) && end_pose == goal) success = true;
    if (success) {
      ++sum_.reached;
      sum_.ratios.push_back(static_cast<double>(steps) / optimal);
    }
    sum_.node_reached += reached_node || success;
    fmt::print("goal {:>2}: ({}, {}, {}) node {:>3}: {} in {} steps (optimal {}), {} help, {} overrides\n", k + 1, goal.x,
               goal.y, goal.heading, gn->node, success ? "REACHED" : reached_node ? "wrong place" : "failed", steps, optimal,
               helps, overrides);
    std::fflush(stdout);
  }
  send_mode(msg::MODE_IDLE);
  sum_.completed = !g_stop;
  return 0;
}

void DemoOperator::collect_health() {
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));  // a fresh health sample from everyone
  fmt::print("\n{:<11} {:>8} {:>8} {:>10} {:>10} {:>10}\n", "component", "cycles", "misses", "exec_p99", "wake_p99", "wake_max");
  for (const auto& c : kComponents) {
    auto& r = *net_->health[c];
    r.read_latest();
    const msg::Health& h = r.latest();
    fmt::print("{:<11} {:>8} {:>8} {:>8.1f}us {:>8.1f}us {:>8.1f}us\n", c, h.cycles(), h.deadline_misses(), h.exec_p99_us(),
               h.wake_p99_us(), h.wake_max_us());
    sum_.components_json += fmt::format(
        "{}\"{}\": {{\"cycles\": {}, \"deadline_misses\": {}, \"period_us\": {:.0f}, \"exec_p50_us\": {:.1f}, "
        "\"exec_p99_us\": {:.1f}, \"wake_p50_us\": {:.1f}, \"wake_p99_us\": {:.1f}, \"wake_max_us\": {:.1f}}}",
        sum_.components_json.empty() ? "" : ", ", c, h.cycles(), h.deadline_misses(), h.period_us(), h.exec_p50_us(),
        h.exec_p99_us(), h.wake_p50_us(), h.wake_p99_us(), h.wake_max_us());
    if (c == "actuator") {
      sum_.e2e50 = h.e2e_p50_us();
      sum_.e2e99 = h.e2e_p99_us();
      sum_.e2emax = h.e2e_max_us();
    }
  }
}

int DemoOperator::report() const {
  const Summary& sum = sum_;
  const double rate = sum.goals ? static_cast<double>(sum.reached) / sum.goals : 0;
  std::vector<double> sorted = sum.ratios;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted.empty() ? 0 : sorted[sorted.size() / 2];
  std::string help;
  for (const auto& [k, v] : sum.help) help += fmt::format("{}\"{}\": {}", help.empty() ? "" : ", ", k, v);
  fmt::print("\ngoals reached {}/{} ({:.0f}%), steps/optimal mean {:.2f} median {:.2f}, help requests {{{}}}, "
             "overrides {}\nend-to-end latency (frame capture -> command applied): p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us\n",
             sum.reached, sum.goals, 100 * rate, mean(sum.ratios), median, help, sum.overrides, sum.e2e50, sum.e2e99, sum.e2emax);
  const std::string json = fmt::format(
      "{{\"completed\": {}, \"train_steps\": {}, \"goals\": {}, \"reached\": {}, \"success_rate\": {:.4f}, "
      "\"goal_node_rate\": {:.4f}, \"steps_ratio_mean\": {:.4f}, \"steps_ratio_median\": {:.4f}, "
      "\"help_requests\": {{{}}}, \"overrides\": {}, \"components\": {{{}}}, "
      "\"e2e_latency_us\": {{\"p50\": {:.1f}, \"p99\": {:.1f}, \"max\": {:.1f}}}}}",
      sum.completed ? "true" : "false", sum.train_steps, sum.goals, sum.reached, rate,
      sum.goals ? static_cast<double>(sum.node_reached) / sum.goals : 0, mean(sum.ratios), median, help, sum.overrides,
      sum.components_json, sum.e2e50, sum.e2e99, sum.e2emax);
  if (const std::string file = cfg_.get_string("report"); !file.empty()) {
    std::ofstream out(file);
    out << json << "\n";
    if (!out) {
      fmt::print(stderr, "engram-demo-operator: could not write the report to {}\n", file);
      return 1;
    }
  }
  return sum.completed ? 0 : 1;
}

}  // namespace engram::demo
