// engram-demo-operator: a scripted person for the simulated deployment.
// It trains the robot (explore mode), then shows it goal images (the view
// rendered at a random reachable pose of the world), answers each help
// request with a one-cycle override of the optimal action (from the
// simulator's ground truth, as a person who knows the place would), and
// scores the run: goals reached, steps against optimal, help requests,
// overrides, deadline misses per component and end-to-end latency.
// Prints as it goes; --report FILE writes the summary as JSON.
#include <fmt/core.h>

#include <csignal>
#include <cstdio>

#include "demo_operator.hpp"
#include "engram/runtime/cli.hpp"

using namespace engram;

namespace {
extern "C" void on_sig(int) { demo::g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  const Config cfg = load_config_or_exit(demo::demo_schema(), argc, argv, "engram-demo-operator",
                                         "a scripted operator for the simulated robot");
  std::signal(SIGINT, on_sig);
  std::signal(SIGTERM, on_sig);
  auto world = sim::load_world(cfg.get_string("world"));
  if (!world) {
    fmt::print(stderr, "engram-demo-operator: {}\n", world.error().message);
    return 2;
  }
  sim::Pose unreachable;
  const std::string u = cfg.get_string("unreachable");
  if (!u.empty() && std::sscanf(u.c_str(), "%d,%d,%d", &unreachable.x, &unreachable.y, &unreachable.heading) != 3) {
    fmt::print(stderr, "engram-demo-operator: --set unreachable=x,y,heading, got '{}'\n", u);
    return 2;
  }
  demo::DemoOperator op(cfg, *world);
  int rc = op.connect();
  if (rc == 0) rc = op.train();
  if (rc == 0 && !u.empty()) rc = op.unreachable_goal(unreachable);
  else if (rc == 0) {
    rc = op.seek_goals();
    if (rc == 0) op.collect_health();
  }
  op.disconnect();  // DDS entities go before main returns
  if (!u.empty() || rc != 0) return rc;
  return op.report();
}
