// Component configuration: YAML text plus --set overrides, read against the
// schema of every key a robot component or engram-eval has. A config that
// loads must give values each component can use: every getter and the
// builders that turn it into the memory's, planner's and simulator's
// settings.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engram/clustering/memory.hpp"
#include "engram/planner/planner_config.hpp"
#include "engram/runtime/component.hpp"
#include "engram/runtime/config.hpp"
#include "engram/sim/sim_config.hpp"

using namespace engram;

namespace {
const ConfigSchema& schema() {
  static const ConfigSchema s = [] {
    ConfigSchema k = rt::Component::base_schema(4000);
    clustering::add_memory_schema(k);
    sim::add_sim_schema(k);
    planner::add_policy_schema(k);
    planner::add_belief_schema(k);
    return k;
  }();
  return s;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // YAML text, then after a NUL byte one --set per line.
  const std::string all(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = all.find('\0');
  const std::string yaml = all.substr(0, nul);
  std::vector<std::string> sets;
  if (nul != std::string::npos) {
    std::size_t at = nul + 1;
    while (at <= all.size() && sets.size() < 8) {
      const std::size_t nl = std::min(all.find('\n', at), all.size());
      sets.push_back(all.substr(at, nl - at));
      at = nl + 1;
    }
  }
  auto cfg = load_config_text(schema(), yaml, "fuzz.yaml", sets);
  if (!cfg) return 0;
  const Config& c = cfg.value();
  (void)c.dump();
  (void)clustering::clusterer_config_from(c);
  (void)clustering::feature_config_from(c);
  (void)sim::render_config_from(c);
  (void)sim::kinematics_config_from(c);
  (void)planner::policy_config_from(c);
  planner::DecisionCycleConfig dc;
  planner::belief_config_into(c, dc);
  return 0;
}
