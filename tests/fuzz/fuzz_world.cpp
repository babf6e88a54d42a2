// World files: YAML with a map, textures, lighting, start and places. A world
// that loads must be one the simulator can run: the robot at the start pose
// sees a rendered view, and every move keeps it on free cells.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engram/sim/kinematics.hpp"
#include "engram/sim/renderer.hpp"
#include "engram/sim/world.hpp"

using namespace engram;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string yaml(reinterpret_cast<const char*>(data), size);
  // Photo walls name files; none exist under this folder, so those fail cleanly.
  auto w = sim::load_world_text(yaml, "fuzz.yaml", "/nonexistent-fuzz-dir");
  if (!w) return 0;
  const sim::World& world = w.value();
  sim::KinematicsConfig kc;
  sim::Kinematics kin(world, kc);
  sim::RenderConfig rc;
  rc.width = 16;
  rc.height = 12;
  sim::Renderer r(world, kc.headings, rc);
  sim::Pose p = world.start;
  if (!kin.valid(p)) __builtin_trap();  // the loader promised a free start cell
  for (int i = 0; i < 8; ++i) {
    (void)r.render(p, static_cast<std::uint64_t>(i));
    p = kin.step(p, planner::action_of(i % 3)).pose;
    if (!kin.valid(p)) __builtin_trap();
  }
  for (const auto& [name, place] : world.places) (void)r.render(place, 0);
  return 0;
}
