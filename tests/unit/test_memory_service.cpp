// clustering::MemoryService in process: the clustering component's step,
// goal answers and memory view, with no DDS and no sleeps.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "alloc_counter.hpp"
#include "engram/clustering/memory_service.hpp"

using namespace engram;
using namespace engram::clustering;

namespace {

MemoryServiceConfig small_config(std::uint32_t nodes = 16) {
  MemoryServiceConfig c;
  c.features.kind = FeatureKind::Hog;
  c.features.width = 4;
  c.features.height = 3;
  c.clusterer.kind = ClustererKind::Bsoc;
  c.clusterer.nodes = nodes;
  c.clusterer.bsoc_merge = BsocMerge::Ward;
  return c;
}

// A 160x120 RGB frame of place `place`: stripes at an angle of its own
// (place x 37 degrees), in a colour of its own, plus +-4 grey levels of noise.
std::vector<std::uint8_t> frame_of(int place, std::uint32_t noise_seed) {
  std::vector<std::uint8_t> f(160 * 120 * 3);
  std::uint32_t s = noise_seed * 2654435761u + 1;
  const double a = place * 37.0 * 3.14159265 / 180.0;
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x) {
      const bool bar = static_cast<int>(std::floor((x * std::cos(a) + y * std::sin(a)) / 10.0)) % 2 == 0;
      const int n = static_cast<int>((s = s * 1103515245u + 12345u) >> 29) - 4;
      for (int c = 0; c < 3; ++c)
        f[(y * 160 + x) * 3 + c] = static_cast<std::uint8_t>(std::clamp((bar ? 190 : 50) + (c == place % 3 ? 40 : 0) + n, 0, 255));
    }
  return f;
}

Image image(const std::vector<std::uint8_t>& f) { return Image{f.data(), f.size(), 160, 120, PixelFormat::Rgb8}; }

}  // namespace

TEST(MemoryService, LearnsPlacesAndAnswersAGoalImageWithTheNodeOfThatPlace) {
  auto made = MemoryService::make(small_config());
  ASSERT_TRUE(made);
  MemoryService& s = **made;
  PerceptResult p;
  std::array<std::uint32_t, 4> node_of{};
  for (int round = 0; round < 5; ++round)
    for (int place = 0; place < 4; ++place) {
      const auto f = frame_of(place, static_cast<std::uint32_t>(round * 10 + place));
      ASSERT_TRUE(s.step(image(f), true, p));
      EXPECT_TRUE(p.learned);
      EXPECT_GE(p.match_count, 1u);
      EXPECT_EQ(p.matches[0].node, p.best.node);
    }
  for (int place = 0; place < 4; ++place) {  // where each place is now, without learning
    const auto f = frame_of(place, 500 + static_cast<std::uint32_t>(place));
    ASSERT_TRUE(s.step(image(f), false, p));
    EXPECT_FALSE(p.learned);
    node_of[static_cast<std::size_t>(place)] = p.best.node;
  }
  EXPECT_EQ(p.memory_version, s.memory().version());
  // A goal image of place 2 (noise never seen): the thread that prepares it is not the cycle.
  GoalRequest r = s.make_goal_request();
  const auto goal = frame_of(2, 999);
  const Image gi = image(goal);
  std::thread([&] { s.prepare_goal(GoalKind::Image, 7, 0, &gi, r); }).join();
  const std::uint64_t before_steps = s.memory().steps();
  const GoalAnswer a = s.answer(r);
  EXPECT_EQ(s.memory().steps(), before_steps) << "a goal is never learned from";
  EXPECT_EQ(a.goal_seq, 7u);
  EXPECT_TRUE(a.valid);
  EXPECT_FALSE(a.unknown_place);
  EXPECT_EQ(a.node, node_of[2]);
  // The current view is the last frame's place (3).
  s.prepare_goal(GoalKind::CurrentView, 8, 0, nullptr, r);
  EXPECT_EQ(s.answer(r).node, node_of[3]);
  // A node goal is valid only for a node in use.
  s.prepare_goal(GoalKind::Node, 9, s.memory().node_count() - 1, nullptr, r);
  EXPECT_TRUE(s.answer(r).valid);
  s.prepare_goal(GoalKind::Node, 10, s.memory().node_count(), nullptr, r);
  EXPECT_FALSE(s.answer(r).valid);
  s.prepare_goal(GoalKind::Clear, 11, 0, nullptr, r);
  EXPECT_FALSE(s.answer(r).valid);
}

TEST(MemoryService, AGoalFarFromEveryNodeIsAnUnknownPlaceAndABrokenImageIsNoGoal) {
  MemoryServiceConfig c = small_config();
  c.goal_match_max = 1e-6f;  // nothing is that close
  auto made = MemoryService::make(c);
  ASSERT_TRUE(made);
  MemoryService& s = **made;
  PerceptResult p;
  const auto f = frame_of(0, 1);
  ASSERT_TRUE(s.step(image(f), true, p));
  GoalRequest r = s.make_goal_request();
  const auto g = frame_of(3, 5);
  const Image gi = image(g);
  s.prepare_goal(GoalKind::Image, 1, 0, &gi, r);
  GoalAnswer a = s.answer(r);
  EXPECT_FALSE(a.valid);
  EXPECT_TRUE(a.unknown_place);
  // Bytes that do not match the size: neither valid nor unknown (not an image at all).
  const Image broken{g.data(), g.size() - 1, 160, 120, PixelFormat::Rgb8};
  s.prepare_goal(GoalKind::Image, 2, 0, &broken, r);
  a = s.answer(r);
  EXPECT_FALSE(r.features_ok);
  EXPECT_FALSE(a.valid);
  EXPECT_FALSE(a.unknown_place);
  EXPECT_FALSE(s.step(broken, true, p)) << "a frame of the wrong byte count is refused";
  EXPECT_FALSE(p.learned);
}

TEST(MemoryService, TheViewIsCopiedInTheCycleAndDrawnElsewhere) {
  auto made = MemoryService::make(small_config(8));
  ASSERT_TRUE(made);
  MemoryService& s = **made;
  PerceptResult p;
  for (int i = 0; i < 12; ++i) {
    const auto f = frame_of(i % 4, static_cast<std::uint32_t>(i));
    ASSERT_TRUE(s.step(image(f), true, p));
  }
  ViewSnapshot v = s.make_view_snapshot();
  s.fill_view(v);
  ASSERT_EQ(v.node_count, s.memory().node_count());
  EXPECT_EQ(v.memory_version, s.memory().version());
  std::uint64_t total = 0;
  for (std::uint32_t i = 0; i < v.node_count; ++i) total += v.counts[i];
  EXPECT_GT(total, 0u);
  const int dims = s.features().dims();
  for (int k = 0; k < dims; ++k) ASSERT_EQ(v.prototypes[static_cast<std::size_t>(k)], s.memory().prototype(0)[k]);
  std::vector<std::uint8_t> thumbs(v.node_count * 16 * 12, 7);
  EXPECT_EQ(render_thumbnails(v, 16, 12, thumbs.data(), v.node_count), v.node_count);
  // Each thumbnail is stretched to its own range: 0 and 255 both appear, unless it is flat.
  for (std::uint32_t i = 0; i < v.node_count; ++i) {
    const auto b = thumbs.begin() + i * 16 * 12, e = b + 16 * 12;
    const auto [lo, hi] = std::minmax_element(b, e);
    if (*lo != *hi) {
      EXPECT_EQ(*lo, 0);
      EXPECT_GE(*hi, 254);
    }
  }
  EXPECT_EQ(render_thumbnails(v, 16, 12, thumbs.data(), 2), 2u) << "bounded by max_nodes";
}

// The cycle's work (step with a full, merging memory; a goal answer; the
// view copy) allocates nothing after warm-up.
TEST(MemoryService, TheCycleAllocatesNothingWithAFullMemory) {
  auto made = MemoryService::make(small_config(8));
  ASSERT_TRUE(made);
  MemoryService& s = **made;
  PerceptResult p;
  std::vector<std::vector<std::uint8_t>> frames;
  for (int i = 0; i < 80; ++i) frames.push_back(frame_of(i % 20, static_cast<std::uint32_t>(i)));
  for (int i = 0; i < 40; ++i) ASSERT_TRUE(s.step(image(frames[static_cast<std::size_t>(i)]), true, p));
  ASSERT_EQ(s.memory().node_count(), 8u) << "full: every learn step now merges";
  GoalRequest r = s.make_goal_request();
  const Image gi = image(frames[3]);
  s.prepare_goal(GoalKind::Image, 1, 0, &gi, r);
  ViewSnapshot v = s.make_view_snapshot();
  const std::uint64_t steps_before = s.memory().steps();
  const long before = test::allocations();
  for (int i = 0; i < 400; ++i) {
    (void)s.step(image(frames[static_cast<std::size_t>(40 + i % 40)]), i % 2 == 0, p);
    (void)s.answer(r);
    if (i % 50 == 0) s.fill_view(v);
  }
  EXPECT_EQ(test::allocations() - before, 0) << "allocations in 400 clustering steps";
  EXPECT_EQ(s.memory().steps() - steps_before, 200u) << "half of the steps learned, on a full memory";
  EXPECT_EQ(s.memory().node_count(), 8u);
}
