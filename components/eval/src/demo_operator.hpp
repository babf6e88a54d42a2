#pragma once
// engram-demo-operator's person (demo_operator.cpp): joins the robot's
// topics, trains it, shows it goals, answers its help requests and scores
// the run. Not real-time safe: a tool.
#include <csignal>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "engram/runtime/dds.hpp"
#include "engram/sim/sim_config.hpp"
#include "engram/sim/optimal_paths.hpp"

namespace engram::demo {

extern volatile std::sig_atomic_t g_stop;  // set by SIGINT / SIGTERM

struct Summary {
  int goals = 0, reached = 0, node_reached = 0, unknown = 0;
  std::vector<double> ratios;
  std::map<std::string, int> help;
  int overrides = 0;
  long train_steps = 0;
  bool completed = false;
  std::string components_json;  // each component's figures, as JSON members
  double e2e50 = 0, e2e99 = 0, e2emax = 0;
};

class DemoOperator {
 public:
  /// `world` outlives the operator.
  DemoOperator(const Config& cfg, const sim::World& world);
  /// Joins DDS and waits for the four robot components. 0 or an exit code.
  int connect();
  /// Explore mode for train_steps steps. 0 or an exit code.
  int train();
  /// One goal from a closed-off pose: a help request is expected. The exit code.
  int unreachable_goal(const sim::Pose& g);
  /// The goals, one after another. 0 or an exit code.
  int seek_goals();
  /// Each component's health, printed and kept for the report.
  void collect_health();
  /// Not a DDS call: prints the summary and writes --report. The exit code.
  int report() const;
  /// Drops every DDS entity (before main returns).
  void disconnect() { net_.reset(); }
  Summary& summary() noexcept { return sum_; }

 private:
  struct Net;
  void send_mode(std::uint32_t mode);
  bool current_pose(sim::Pose& out);
  // Counts the motions; `reached` only by a goal reached for goal `goal_seq`
  // (a late one for the goal before is not this goal's).
  void drain_commands(long& motions, bool& reached, std::uint64_t goal_seq = 0);
  struct GoalAnswer {
    bool valid = false, unknown_place = false;
    std::uint32_t node = 0;
    std::uint64_t goal_seq = 0;
  };
  std::optional<GoalAnswer> show_goal(const sim::Pose& g);

  const Config& cfg_;
  const sim::World& world_;
  sim::KinematicsConfig kc_;
  sim::Kinematics kin_;
  sim::OptimalPaths paths_;
  sim::Renderer renderer_;
  std::mt19937_64 rng_;
  std::shared_ptr<Net> net_;
  Summary sum_;
};

/// The operator's configuration keys.
ConfigSchema demo_schema();

}  // namespace engram::demo
