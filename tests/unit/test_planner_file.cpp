// engram-planner's chain file (planner/planner_files.hpp's ChainFile): with
// map.kind=experience it is a map file, the experience map with the chain
// over its experiences; a restarted planner goes on from it; a file of the
// other kind is refused with a message saying why, and left untouched.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "engram/planner/planner_config.hpp"
#include "engram/planner/planner_files.hpp"

using namespace engram;
using engram::clustering::Match;

namespace {

planner::DecisionCycleConfig config(map::MapKind kind) {
  planner::DecisionCycleConfig c;
  c.chain = planner::ChainConfig{64, 3, 8};
  c.map.kind = kind;
  c.map.capacity = 64;
  return c;
}

// The cycle sees `n` places in a row, each its own view, moving forward.
void explore(planner::DecisionCycle& dc, std::uint32_t n) {
  planner::PerceptInput p;
  planner::ActuatorInput act;
  planner::CycleInput in;
  dc.set_mode(planner::Mode::Explore, true);
  std::int64_t now = 0;
  std::uint64_t frame = 0;
  for (std::uint32_t step = 0; step < 4 * n; ++step) {
    p = planner::PerceptInput{};
    p.frame_seq = ++frame;
    p.frame_stamp_ns = now;
    p.node = step % n;
    p.match_count = 1;
    p.matches[0] = Match{p.node, 0.5f};
    in = planner::CycleInput{};
    in.now_ns = now;
    in.percept = &p;
    in.percept_fresh = true;
    in.actuator = &act;
    const planner::CycleOutput& out = dc.step(in);
    if (out.decided && out.decision.action != planner::Action::Stop) {
      act = planner::ActuatorInput{out.decision_seq, true, now + 1};
      act.has_odometry = true;
      act.odometry = map::Odometry{0.5f, 0.0f};
    }
    now += 10'000'000;
  }
}

// A planner of `kind` with file `f`: starts it, explores, saves at the stop.
void explore_and_save(map::MapKind kind, const std::string& f) {
  planner::DecisionCycle dc(config(kind));
  planner::MemorySync sync(64);
  planner::ChainFile file;
  ASSERT_TRUE(file.start(f, dc, sync));
  explore(dc, 6);
  file.stop_and_save(dc, sync);
}

std::string bytes_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

class PlannerFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("engram-planner-file-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const char* name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

}  // namespace

TEST_F(PlannerFile, ARestartedPlannerGoesOnFromItsMapAndItsChain) {
  const std::string f = path("map.mem");
  std::uint32_t experiences = 0;
  std::uint64_t transitions = 0;
  {
    planner::DecisionCycle dc(config(map::MapKind::Experience));
    planner::MemorySync sync(64);
    planner::ChainFile file;
    ASSERT_TRUE(file.start(f, dc, sync));
    explore(dc, 6);
    experiences = dc.experience_map().size();
    transitions = dc.chain().transitions();
    ASSERT_GT(experiences, 0u);
    ASSERT_GT(transitions, 0u);
    file.stop_and_save(dc, sync);
  }
  planner::DecisionCycle again(config(map::MapKind::Experience));
  planner::MemorySync sync(64);
  planner::ChainFile file;
  ASSERT_TRUE(file.start(f, again, sync));
  EXPECT_EQ(again.experience_map().size(), experiences);
  EXPECT_EQ(again.chain().transitions(), transitions);
  file.stop_and_save(again, sync);
}

TEST_F(PlannerFile, AChainFileIsRefusedByAMapPlannerAndAMapFileByAChainPlanner) {
  const std::string chain = path("chain.mem"), mapf = path("map.mem");
  explore_and_save(map::MapKind::None, chain);
  explore_and_save(map::MapKind::Experience, mapf);
  const std::string chain_bytes = bytes_of(chain), map_bytes = bytes_of(mapf);
  {
    planner::DecisionCycle dc(config(map::MapKind::Experience));
    planner::MemorySync sync(64);
    planner::ChainFile file;
    const Status st = file.start(chain, dc, sync);
    ASSERT_FALSE(st);
    EXPECT_NE(st.error().message.find("holds a 'markov-chain'"), std::string::npos) << st.error().message;
    EXPECT_NE(st.error().message.find("map.kind=experience reads a map file"), std::string::npos) << st.error().message;
    EXPECT_EQ(dc.experience_map().size(), 0u);
  }
  {
    planner::DecisionCycle dc(config(map::MapKind::None));
    planner::MemorySync sync(64);
    planner::ChainFile file;
    const Status st = file.start(mapf, dc, sync);
    ASSERT_FALSE(st);
    EXPECT_NE(st.error().message.find("map.kind=none reads a chain file"), std::string::npos) << st.error().message;
    EXPECT_EQ(dc.chain().transitions(), 0u);
  }
  EXPECT_EQ(bytes_of(chain), chain_bytes);
  EXPECT_EQ(bytes_of(mapf), map_bytes);
}

TEST_F(PlannerFile, AMapWhoseChainPartIsDamagedChangesNothing) {
  const std::string f = path("map.mem");
  planner::DecisionCycle dc(config(map::MapKind::Experience));
  explore(dc, 6);
  // A valid container and map, with a chain part that is not a chain.
  ASSERT_TRUE(map::save_map(f, dc.experience_map(), std::vector<char>{'n', 'o', 't', ' ', 'a', ' ', 'c', 'h', 'a', 'i', 'n'}));
  planner::DecisionCycle fresh(config(map::MapKind::Experience));
  planner::MemorySync sync(64);
  planner::ChainFile file;
  EXPECT_FALSE(file.start(f, fresh, sync));
  EXPECT_EQ(fresh.experience_map().size(), 0u);
  EXPECT_EQ(fresh.chain().transitions(), 0u);
}

TEST_F(PlannerFile, TheOperatorsLastModeIsKeptBesideTheChainFileAndADamagedOneIsIgnored) {
  const std::string chain = path("chain.mem");
  planner::ModeFile out;
  planner::Mode m = planner::Mode::Idle;
  bool learning = true;
  EXPECT_FALSE(out.load(chain, m, learning)) << "nothing saved yet";
  out.set_path(chain);
  out.save_if_changed(planner::Mode::Explore, false);
  planner::ModeFile in;
  ASSERT_TRUE(in.load(chain, m, learning));
  EXPECT_EQ(m, planner::Mode::Explore);
  EXPECT_FALSE(learning);
  // A damaged file: the planner starts in planner.mode, and the file stays.
  std::ofstream(chain + ".mode", std::ios::binary | std::ios::trunc) << "garbage";
  planner::ModeFile bad;
  m = planner::Mode::Seek;
  EXPECT_FALSE(bad.load(chain, m, learning));
  EXPECT_EQ(m, planner::Mode::Seek);
  EXPECT_EQ(bytes_of(chain + ".mode"), "garbage");
}
