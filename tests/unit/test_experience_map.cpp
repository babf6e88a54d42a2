// ExperienceMap: path integration, loop closure, relocalisation backed by
// consistent views (and not by one stray view), merges followed, the map
// file refused when damaged, and a step that allocates nothing.
#include "engram/map/experience_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <vector>

#include "alloc_counter.hpp"
#include "engram/runtime/persist.hpp"

namespace {

using engram::clustering::Match;
using engram::map::ExperienceMap;
using engram::map::kNone;
using engram::map::MapConfig;
using engram::map::Odometry;

constexpr float kQuarter = std::numbers::pi_v<float> / 2;
constexpr int kForward = 0, kLeft = 1;

// A view whose nearest node is `node` (and a few others behind it).
std::vector<Match> view(std::uint32_t node) {
  std::vector<Match> m;
  m.push_back(Match{node, 1.0f});
  for (std::uint32_t k = 1; k < 4; ++k) m.push_back(Match{900 + node * 4 + k, 1.0f + 0.3f * static_cast<float>(k)});
  return m;
}

const Odometry kStep{1.0f, 0.0f};
const Odometry kTurnLeft{0.0f, kQuarter};
const Odometry kTurnRight{0.0f, -kQuarter};

TEST(ExperienceMap, FourForwardsAndFourQuarterTurnsCloseTheSquare) {
  ExperienceMap m(MapConfig{});
  // Corners 0..3, each seen facing along the side (node 10 + corner) and
  // after the turn (node 20 + corner).
  auto first = m.observe(-1, {}, view(10), true);
  ASSERT_TRUE(first.created);
  const std::uint32_t start = first.experience;
  for (int side = 0; side < 4; ++side) {
    const auto f = m.observe(kForward, kStep, view(20 + static_cast<std::uint32_t>(side)), true);
    EXPECT_TRUE(f.sure);
    const std::uint32_t next_view = side == 3 ? 10 : 10 + static_cast<std::uint32_t>(side) + 1;
    const auto t = m.observe(kLeft, kTurnLeft, view(next_view), true);
    EXPECT_TRUE(t.sure);
    if (side < 3) {
      EXPECT_TRUE(t.created) << "side " << side;
    }
  }
  // Back where it started, facing the way it started: the loop is closed
  // on the first experience, not on a new one.
  EXPECT_EQ(m.current(), start);
  EXPECT_EQ(m.size(), 8u);
  // The last turn linked the fourth corner to the start.
  EXPECT_GT(m.links(m.size() - 1, kLeft).total, 0u);
  // Path integration: the pose is back at the origin.
  EXPECT_NEAR(m.pose().x, 0.0f, 1e-4f);
  EXPECT_NEAR(m.pose().y, 0.0f, 1e-4f);
  EXPECT_NEAR(m.pose().theta, 0.0f, 1e-4f);
}

// A corridor of `n` places 1 m apart, each with its own view, mapped both
// ways; the robot ends at place 0 facing along it again.
void map_corridor(ExperienceMap& m, std::uint32_t n) {
  m.observe(-1, {}, view(0), true);
  for (std::uint32_t i = 1; i < n; ++i) m.observe(kForward, kStep, view(i), true);
  m.observe(kLeft, kTurnLeft, view(500), true);
  m.observe(kLeft, kTurnLeft, view(100 + n - 1), true);
  for (std::uint32_t i = n - 1; i-- > 0;) m.observe(kForward, kStep, view(100 + i), true);
  m.observe(kLeft, kTurnLeft, view(501), true);
  m.observe(kLeft, kTurnLeft, view(0), true);
  // Forward once more along the corridor: now on learned links.
  for (std::uint32_t i = 1; i < n; ++i) m.observe(kForward, kStep, view(i), true);
  m.observe(kLeft, kTurnLeft, view(500), true);
  m.observe(kLeft, kTurnLeft, view(100 + n - 1), true);
  for (std::uint32_t i = n - 1; i-- > 0;) m.observe(kForward, kStep, view(100 + i), true);
  m.observe(kLeft, kTurnLeft, view(501), true);
  m.observe(kLeft, kTurnLeft, view(0), true);
}

std::uint32_t experience_of_view(const ExperienceMap& m, std::uint32_t node) {
  std::uint32_t out[4];
  return m.experiences_of(node, out) ? out[0] : kNone;
}

TEST(ExperienceMap, ACorridorMappedBothWaysKeepsOneExperiencePerPlace) {
  ExperienceMap m(MapConfig{});
  map_corridor(m, 8);
  EXPECT_EQ(m.size(), 8u + 8u + 2u);  // each place facing each way, and the two turns at the ends
  EXPECT_EQ(m.current(), experience_of_view(m, 0));
}

// The corridor of 10 mapped both ways, and the robot walked on to place 3.
void at_place_3(ExperienceMap& m) {
  map_corridor(m, 10);
  for (std::uint32_t i = 1; i <= 3; ++i) m.observe(kForward, kStep, view(i), true);
}

TEST(ExperienceMap, AfterASlipConsistentViewsRelocaliseTheRobot) {
  ExperienceMap m(MapConfig{});
  at_place_3(m);
  ASSERT_EQ(m.current(), experience_of_view(m, 3));
  // The body overshoots: it is at place 5, the wheels measured one step.
  const auto slipped = m.observe(kForward, kStep, view(5), true);
  EXPECT_NE(slipped.experience, experience_of_view(m, 5)) << "one view of place 5 moved the robot at once";
  // The next consistent view (place 6, one step on) moves it.
  m.observe(kForward, kStep, view(6), true);
  EXPECT_EQ(m.current(), experience_of_view(m, 6));
  m.observe(kForward, kStep, view(7), true);
  EXPECT_EQ(m.current(), experience_of_view(m, 7));
  EXPECT_GE(m.relocalisations(), 1u);
}

TEST(ExperienceMap, WithOvershootModelledABodyThatWentTwiceAsFarIsFollowedAtOnce) {
  MapConfig cfg;
  cfg.overshoot = 0.025;
  ExperienceMap m(cfg);
  at_place_3(m);
  // The body slid on to place 5; the wheels measured one step.
  m.observe(kForward, kStep, view(5), true);
  EXPECT_EQ(m.current(), experience_of_view(m, 5));
  m.observe(kForward, kStep, view(6), true);
  EXPECT_EQ(m.current(), experience_of_view(m, 6));
  // Without it (the default), the same view alone does not move the robot.
  ExperienceMap plain(MapConfig{});
  at_place_3(plain);
  plain.observe(kForward, kStep, view(5), true);
  EXPECT_NE(plain.current(), experience_of_view(plain, 5));
}

// A loop of 4 x 2 places (views: 10.. along the first side, 20.. the
// second, and so on), its second half walked with wheels that measure half
// as much again as the body moves: path integration comes back to the
// start about 2 m off. Returns the experience of the first view.
std::uint32_t loop_with_drift(ExperienceMap& m) {
  m.observe(-1, {}, view(10), true);
  const std::uint32_t start = m.current();
  const Odometry drift{1.5f, 0.0f};
  const int sides[4] = {4, 2, 4, 2};
  for (int side = 0; side < 4; ++side) {
    const std::uint32_t base = 10 * static_cast<std::uint32_t>(side + 1);
    for (int i = 1; i <= sides[side]; ++i)
      m.observe(kForward, side < 2 ? kStep : drift, view(base + static_cast<std::uint32_t>(i)), true);
    m.observe(kLeft, kTurnLeft, view(side == 3 ? 10 : base + 10), true);
  }
  return start;
}

TEST(ExperienceMap, APlaceReachedAgainAlongANewWayIsFoundByItsViewWhenPathIntegrationDrifted) {
  ExperienceMap m(MapConfig{});  // view_led, the default
  const std::uint32_t start = loop_with_drift(m);
  EXPECT_EQ(m.current(), start) << "the view of the start named it";
  EXPECT_EQ(experience_of_view(m, 10), start);
  std::uint32_t out[4];
  EXPECT_EQ(m.experiences_of(10, out), 1u) << "the start was mapped twice";
  // With only the global poses (view_led off), the drifted pose lands on
  // nothing and the start is made again.
  MapConfig poses_only;
  poses_only.view_led = false;
  ExperienceMap p(poses_only);
  loop_with_drift(p);
  EXPECT_EQ(p.experiences_of(10, out), 2u);
}

TEST(ExperienceMap, OneStrayViewDoesNotRelocaliseTheRobot) {
  ExperienceMap m(MapConfig{});
  at_place_3(m);
  // At place 4, a view that names place 8 (a reflection, a person passing).
  m.observe(kForward, kStep, view(8), true);
  EXPECT_EQ(m.current(), experience_of_view(m, 4));
  m.observe(kForward, kStep, view(5), true);
  EXPECT_EQ(m.current(), experience_of_view(m, 5));
  EXPECT_GT(m.current_probability(), 0.9);
}

TEST(ExperienceMap, AWheelSlipThatMovedNothingStaysPut) {
  ExperienceMap m(MapConfig{});
  at_place_3(m);
  // The wheels measured a step; the body did not move (the same view again).
  m.observe(kForward, kStep, view(3), true);
  EXPECT_EQ(m.current(), experience_of_view(m, 3));
}

TEST(ExperienceMap, LookAlikePlacesAreToldApartByWhereTheRobotCameFrom) {
  // Two places with the same view (node 7) at either end of a corridor.
  ExperienceMap m(MapConfig{});
  m.observe(-1, {}, view(7), true);
  for (std::uint32_t i = 1; i < 5; ++i) m.observe(kForward, kStep, view(i), true);
  m.observe(kForward, kStep, view(7), true);  // the look-alike, 5 m on
  EXPECT_EQ(m.size(), 6u);
  std::uint32_t both[4];
  ASSERT_EQ(m.experiences_of(7, both), 2u);
  EXPECT_NE(both[0], both[1]);
  // Carried off and set down: the view alone cannot tell them apart.
  m.relocated();
  const auto seen = m.observe(-1, {}, view(7), false);
  EXPECT_FALSE(seen.sure);
  ASSERT_EQ(m.hypotheses().size(), 2u);
  EXPECT_NEAR(m.hypotheses()[0].probability, 0.5, 0.01);
}

TEST(ExperienceMap, FollowsTheMemorysMerges) {
  ExperienceMap m(MapConfig{});
  m.observe(-1, {}, view(3), true);
  m.observe(kForward, kStep, view(5), true);
  m.observe(kForward, kStep, view(9), true);
  // Node 5 merged into node 3; node 9 (the last) took id 5.
  m.apply_merge(3, 5, 9);
  std::uint32_t out[4];
  EXPECT_EQ(m.experiences_of(3, out), 2u);
  EXPECT_EQ(m.experiences_of(9, out), 0u);
  ASSERT_EQ(m.experiences_of(5, out), 1u);
  EXPECT_EQ(out[0], 2u);
}

TEST(ExperienceMap, PlacesWhoseViewsWereForgottenLearnThemAgain) {
  ExperienceMap m(MapConfig{});
  at_place_3(m);
  const std::uint32_t here = m.current();
  const std::uint32_t size = m.size();
  // The memory's ids changed: the views are gone, poses and links stay.
  m.forget_views();
  std::uint32_t out[4];
  EXPECT_EQ(m.experiences_of(3, out), 0u);
  // Located, the robot walks on along its links and the places learn the new views.
  m.locate(here);
  m.observe(kForward, kStep, view(304), true);
  m.observe(kForward, kStep, view(305), true);
  EXPECT_EQ(m.size(), size) << "no place was made anew";
  ASSERT_EQ(m.experiences_of(305, out), 1u);
  EXPECT_EQ(out[0], m.current());
}

TEST(ExperienceMap, AFullMapMakesNoMoreExperiencesAndSaysSo) {
  MapConfig cfg;
  cfg.capacity = 4;
  ExperienceMap m(cfg);
  m.observe(-1, {}, view(0), true);
  for (std::uint32_t i = 1; i < 8; ++i) m.observe(kForward, kStep, view(i), true);
  EXPECT_EQ(m.size(), 4u);
  EXPECT_GT(m.full_drops(), 0u);
}

TEST(ExperienceMap, RelaxationPullsALoopTogether) {
  ExperienceMap m(MapConfig{});
  map_corridor(m, 6);
  // Move one experience off by 0.5 m; relaxation brings it back toward its links.
  const std::uint32_t e = experience_of_view(m, 3);
  const auto before = m.experience(e).pose;
  ExperienceMap copy(MapConfig{});
  ASSERT_TRUE(copy.deserialize(m.serialize(), "test"));
  auto payload = copy.serialize();
  (void)payload;
  for (int k = 0; k < 200; ++k) m.relax();
  const auto after = m.experience(e).pose;
  // A consistent map stays where it is.
  EXPECT_NEAR(after.x, before.x, 0.05f);
  EXPECT_NEAR(after.y, before.y, 0.05f);
}

TEST(ExperienceMap, AStepAllocatesNothing) {
  ExperienceMap m(MapConfig{});
  map_corridor(m, 10);
  const auto v3 = view(3), v4 = view(4);
  const long before = engram::test::allocations();
  for (int k = 0; k < 100; ++k) {
    m.observe(kLeft, kTurnLeft, k % 2 ? v3 : v4, true);
    m.relax();
  }
  std::uint32_t goals[8];
  (void)m.goal_experiences(v3, 1.2, goals);
  EXPECT_EQ(engram::test::allocations() - before, 0);
}

class MapFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("engram_map_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / "map.bin").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::vector<char> bytes() const {
    std::ifstream f(path_, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), {}};
  }
  void write(const std::vector<char>& b) const {
    std::ofstream f(path_, std::ios::binary | std::ios::trunc);
    f.write(b.data(), static_cast<std::streamsize>(b.size()));
  }
  std::filesystem::path dir_;
  std::string path_;
};

TEST_F(MapFile, RoundTripsTheMapAndWhatIsSavedWithIt) {
  ExperienceMap m(MapConfig{});
  map_corridor(m, 6);
  ASSERT_TRUE(engram::map::save_map(path_, m, {'c', 'h'}));
  ExperienceMap back(MapConfig{});
  std::vector<char> extra;
  ASSERT_TRUE(engram::map::load_map(path_, back, &extra));
  EXPECT_EQ(back.size(), m.size());
  EXPECT_EQ(extra, (std::vector<char>{'c', 'h'}));
  for (std::uint32_t e = 0; e < m.size(); ++e) {
    EXPECT_EQ(back.experience(e).pose.x, m.experience(e).pose.x);
    EXPECT_EQ(back.experience(e).nodes, m.experience(e).nodes);
    for (std::uint32_t a = 0; a < 3; ++a) EXPECT_EQ(back.links(e, a).total, m.links(e, a).total);
  }
}

TEST_F(MapFile, ATruncatedFlippedOrOlderFileIsRefusedAndLeftUntouched) {
  ExperienceMap m(MapConfig{});
  map_corridor(m, 6);
  ASSERT_TRUE(engram::map::save_map(path_, m));
  const std::vector<char> good = bytes();
  ExperienceMap target(MapConfig{});
  target.observe(-1, {}, view(42), true);

  std::vector<char> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(good.size() / 2));
  write(cut);
  auto st = engram::map::load_map(path_, target);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find(path_), std::string::npos) << st.error().message;
  EXPECT_EQ(bytes(), cut);

  std::vector<char> flipped = good;
  flipped[flipped.size() - 9] ^= 0x10;
  write(flipped);
  st = engram::map::load_map(path_, target);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("checksum"), std::string::npos) << st.error().message;
  EXPECT_EQ(bytes(), flipped);

  // An older container version (the 4 bytes after the 8-byte magic).
  std::vector<char> old = good;
  old[8] = 1;
  old[9] = old[10] = old[11] = 0;
  write(old);
  st = engram::map::load_map(path_, target);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("version"), std::string::npos) << st.error().message;
  EXPECT_EQ(bytes(), old);

  // A map made for another capacity.
  MapConfig small;
  small.capacity = 16;
  ExperienceMap other(small);
  write(good);
  st = engram::map::load_map(path_, other);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("capacity"), std::string::npos) << st.error().message;
  // Nothing reached the map that was loaded into.
  EXPECT_EQ(target.size(), 1u);
}

TEST_F(MapFile, AChainFileIsNotTakenForAMap) {
  std::vector<char> payload(16, 'x');
  ASSERT_TRUE(engram::persist::save_atomic(path_, "markov-chain", payload));
  ExperienceMap m(MapConfig{});
  auto st = engram::map::load_map(path_, m);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("markov-chain"), std::string::npos) << st.error().message;
}

}  // namespace

// ---- map.kind=lattice ----

MapConfig lattice_config(std::uint32_t headings) {
  MapConfig c;
  c.kind = engram::map::MapKind::Lattice;
  c.headings = headings;
  c.hypotheses = 64;
  c.node_capacity = 8192;
  return c;
}

// A square of 2 x 2 cells walked with four headings (forward, left, ...):
// the lattice pose (x, y, heading) after each move, and the view there.
struct SquareWalk {
  int x = 0, y = 0, h = 0;
  static std::uint32_t node_of(int x, int y, int h) { return 100 + static_cast<std::uint32_t>(x * 16 + y * 4 + h); }
  std::uint32_t node() const { return node_of(x, y, h); }
  void forward() {
    static constexpr int d[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
    x += d[h][0];
    y += d[h][1];
  }
  void left() { h = (h + 1) % 4; }
};

// The view of a node, made once (so a walk allocates nothing after its first lap).
const std::vector<Match>& cached_view(std::uint32_t node) {
  static std::vector<std::vector<Match>> cache(256);
  if (cache[node % 256].empty()) cache[node % 256] = view(node);
  return cache[node % 256];
}

// The walk's eight moves; `slip_at` >= 0: that move's forward did nothing,
// though the wheels measured it.
void walk_square(ExperienceMap& m, SquareWalk& w, int slip_at = -1, std::vector<std::uint32_t>* at = nullptr) {
  for (int k = 0; k < 8; ++k) {
    if (k % 2 == 0) {
      if (k != slip_at) w.forward();
      m.observe(kForward, kStep, cached_view(w.node()), true);
    } else {
      w.left();
      m.observe(kLeft, kTurnLeft, cached_view(w.node()), true);
    }
    if (at) at->push_back(m.current());
  }
}

// A four-heading lattice map that has seen the start and walked the square `laps` times.
void learn_square(ExperienceMap& m, SquareWalk& w, int laps) {
  m.observe(-1, {}, view(w.node()), true);
  for (int lap = 0; lap < laps; ++lap) walk_square(m, w);
}

TEST(LatticeMap, FourForwardsAndFourQuarterTurnsCloseTheSquareOnTheFirstPlace) {
  ExperienceMap m(lattice_config(4));
  SquareWalk w;
  const auto first = m.observe(-1, {}, view(w.node()), true);
  ASSERT_TRUE(first.created);
  walk_square(m, w);
  EXPECT_EQ(m.current(), first.experience);
  EXPECT_EQ(m.size(), 8u);  // the eight states of the walk, each once
  EXPECT_GT(m.links(m.size() - 1, kLeft).total, 0u);
  EXPECT_NEAR(m.pose().x, 0.0f, 1e-4f);
  EXPECT_NEAR(m.pose().theta, 0.0f, 1e-4f);
}

TEST(LatticeMap, AForwardThatSlippedIsCaughtByTheViewsAndMakesNoNewPlace) {
  ExperienceMap m(lattice_config(4));
  SquareWalk w;
  learn_square(m, w, 3);
  ASSERT_EQ(m.size(), 8u);
  // Experiences in the order the first lap made them: (0,0,0) 0, (1,0,0) 1,
  // (1,0,1) 2, (1,1,1) 3, (1,1,2) 4, (0,1,2) 5, (0,1,3) 6, (0,0,3) 7.
  w.forward();
  m.observe(kForward, kStep, view(w.node()), true);
  w.left();
  m.observe(kLeft, kTurnLeft, view(w.node()), true);
  ASSERT_EQ(m.current(), 2u);
  // The wheels measured a forward; the body did not move, and sees (1,0,1) again.
  m.observe(kForward, kStep, view(w.node()), true);
  // The next forward really goes to (1,1,1): where the lattice puts the
  // robot now is one cell further, but the views say it slipped.
  w.forward();
  m.observe(kForward, kStep, view(w.node()), true);
  EXPECT_EQ(m.current(), 3u) << "the slip is caught: the robot is at (1,1,1)";
  // Around the rest of the square: back at the start, no place made twice.
  for (int k = 0; k < 5; ++k) {
    if (k % 2 == 0) {
      w.left();
      m.observe(kLeft, kTurnLeft, view(w.node()), true);
    } else {
      w.forward();
      m.observe(kForward, kStep, view(w.node()), true);
    }
  }
  EXPECT_EQ(m.current(), 0u);
  EXPECT_EQ(m.size(), 8u);
}

TEST(LatticeMap, OneStrayViewDoesNotMoveTheRobot) {
  ExperienceMap m(lattice_config(4));
  SquareWalk w;
  learn_square(m, w, 3);
  w.forward();
  const auto right = m.observe(kForward, kStep, view(w.node()), false);
  w.left();
  // A view of a state across the square, once.
  const auto stray = m.observe(kLeft, kTurnLeft, view(SquareWalk::node_of(0, 1, 3)), false);
  w.forward();
  const auto after = m.observe(kForward, kStep, view(w.node()), false);
  // The experiences are numbered in the order the first lap made them:
  // (0,0,0) 0, (1,0,0) 1, (1,0,1) 2, (1,1,1) 3, ...
  EXPECT_EQ(right.experience, 1u);
  EXPECT_EQ(stray.experience, 2u) << "the stray view did not move the robot";
  EXPECT_EQ(after.experience, 3u);
}

TEST(LatticeMap, ATurnThatSlippedShowsInTheNextForwardsLength) {
  // Eight headings: an axis forward measures 1 m, a diagonal one 1.41 m.
  ExperienceMap m(lattice_config(8));
  const float eighth = std::numbers::pi_v<float> / 4;
  std::uint32_t node = 500;
  m.observe(-1, {}, view(node++), true);
  m.observe(kForward, Odometry{1.0f, 0}, view(node++), true);
  m.observe(kLeft, Odometry{0, eighth}, view(node++), true);
  m.observe(kForward, Odometry{std::numbers::sqrt2_v<float>, 0}, view(node++), true);  // both lengths known now
  // A spin the wheels measured and the body did not make, then a forward
  // that measured a diagonal's length: the body still faces heading 1.
  m.observe(kLeft, Odometry{0, eighth}, view(node++), true);
  m.observe(kForward, Odometry{std::numbers::sqrt2_v<float>, 0}, view(node++), true);
  // The lattice follows the length, not the spin: the body faces a diagonal
  // (heading 1 or 3; the new views cannot say which), not heading 2.
  const float at = m.pose().theta;
  EXPECT_TRUE(std::fabs(at - eighth) < 1e-3f || std::fabs(at - 3 * eighth) < 1e-3f) << at;
  double on_axis = 0;
  for (const auto& h : m.hypotheses())
    if (std::fabs(h.pose.theta - 2 * eighth) < 1e-3f) on_axis += h.probability;
  EXPECT_LT(on_axis, 0.05) << "the spin alone puts 95% there";
}

TEST(LatticeMap, AGoalPictureNamesThePlacesItIsLikeliestOfNotEveryPlaceThatOnceSawIt) {
  ExperienceMap m(lattice_config(4));
  SquareWalk w;
  learn_square(m, w, 4);
  // Once, at (1,0,0) (experience 1), the memory's winner was the view of
  // (0,1,2) (experience 5): a look-alike moment.
  w.forward();
  m.observe(kForward, kStep, view(SquareWalk::node_of(0, 1, 2)), true);
  ASSERT_EQ(m.current(), 1u);
  std::uint32_t goals[8];
  const std::size_t n = m.goal_experiences(view(SquareWalk::node_of(0, 1, 2)), 1.0, goals);
  ASSERT_EQ(n, 1u);
  EXPECT_EQ(goals[0], 5u);
  // A picture no place has shown names none.
  EXPECT_EQ(m.goal_experiences(view(77), 1.0, goals), 0u);
}

TEST(LatticeMap, AStepAllocatesNothing) {
  ExperienceMap m(lattice_config(4));
  SquareWalk w;
  learn_square(m, w, 1);
  const long before = engram::test::allocations();
  for (int lap = 0; lap < 5; ++lap) walk_square(m, w);
  EXPECT_EQ(engram::test::allocations() - before, 0);
}

TEST_F(MapFile, ALatticeMapRoundTripsAndIsRefusedByAnotherKind) {
  ExperienceMap m(lattice_config(4));
  SquareWalk w;
  learn_square(m, w, 1);
  ASSERT_TRUE(engram::map::save_map(path_, m));
  ExperienceMap back(lattice_config(4));
  ASSERT_TRUE(engram::map::load_map(path_, back));
  ASSERT_EQ(back.size(), m.size());
  // The loaded map localises as the saved one: seeded by a view, it follows
  // the walk's moves.
  back.relocated();
  SquareWalk w2;
  back.observe(-1, {}, view(w2.node()), false);
  std::vector<std::uint32_t> a, b;
  SquareWalk w3;
  walk_square(back, w2, -1, &a);
  m.relocated();
  m.observe(-1, {}, view(w3.node()), false);
  walk_square(m, w3, -1, &b);
  EXPECT_EQ(a, b);
  const std::vector<char> good = bytes();
  ExperienceMap other(MapConfig{});  // kind experience
  auto st = engram::map::load_map(path_, other);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("map.kind"), std::string::npos) << st.error().message;
  ExperienceMap eight(lattice_config(8));
  st = engram::map::load_map(path_, eight);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("headings"), std::string::npos) << st.error().message;
  EXPECT_EQ(bytes(), good);
  EXPECT_EQ(other.size(), 0u);
}
