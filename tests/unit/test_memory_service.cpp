// clustering::MemoryService in process: the clustering component's step,
// goal answers and memory view, with no DDS and no sleeps.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <thread>

#include "alloc_counter.hpp"
#include "engram/clustering/memory_file.hpp"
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

// A goal picture no place looks like is watched for: the first frame of
// that place (a view whose node is within memory.goal_match_max of the
// picture) answers it with its node, once; frames of other places do not.
TEST(MemoryService, AGoalPictureNoPlaceLooksLikeIsFoundWhenItsPlaceIsSeen) {
  // How near a view of a known place and of an unknown one come, to set the limit between.
  auto probe = MemoryService::make(small_config());
  ASSERT_TRUE(probe);
  PerceptResult p;
  for (int i = 0; i < 9; ++i) ASSERT_TRUE((*probe)->step(image(frame_of(i % 3, static_cast<std::uint32_t>(i))), true, p));
  std::vector<float> x(static_cast<std::size_t>((*probe)->features().dims()));
  ASSERT_TRUE((*probe)->view_features(image(frame_of(1, 77)), x.data()));
  const float seen = (*probe)->memory().classify(x.data()).distance;
  ASSERT_TRUE((*probe)->view_features(image(frame_of(3, 77)), x.data()));
  const float unseen = (*probe)->memory().classify(x.data()).distance;
  ASSERT_LT(seen, unseen);

  MemoryServiceConfig c = small_config();
  c.goal_match_max = (seen + unseen) / 2;
  auto made = MemoryService::make(c);
  ASSERT_TRUE(made);
  MemoryService& s = **made;
  for (int i = 0; i < 9; ++i) ASSERT_TRUE(s.step(image(frame_of(i % 3, static_cast<std::uint32_t>(i))), true, p));
  GoalRequest r = s.make_goal_request();
  const auto g = frame_of(3, 5);  // place 3: never seen
  const Image gi = image(g);
  s.prepare_goal(GoalKind::Image, 7, 0, &gi, r);
  const GoalAnswer a = s.answer_and_watch(r);
  EXPECT_TRUE(a.unknown_place);
  EXPECT_TRUE(s.watching());
  for (int i = 0; i < 6; ++i) {
    ASSERT_TRUE(s.step(image(frame_of(i % 3, static_cast<std::uint32_t>(100 + i))), true, p));
    EXPECT_FALSE(p.goal_found) << "a view of place " << i % 3;
  }
  ASSERT_TRUE(s.step(image(frame_of(3, 200)), true, p));
  ASSERT_TRUE(p.goal_found) << "the first view of the place in the picture";
  EXPECT_EQ(s.found_goal().goal_seq, 7u);
  EXPECT_TRUE(s.found_goal().valid);
  EXPECT_EQ(s.found_goal().node, p.best.node);
  EXPECT_FALSE(s.watching());
  ASSERT_TRUE(s.step(image(frame_of(3, 201)), true, p));
  EXPECT_FALSE(p.goal_found) << "answered once";
  // A picture of a known place is answered at once and stops any watch.
  s.prepare_goal(GoalKind::Image, 8, 0, &gi, r);
  EXPECT_TRUE(s.answer_and_watch(r).valid);
  EXPECT_FALSE(s.watching());
  // Without memory.goal_match_max every picture names a node: nothing to watch.
  auto plain = MemoryService::make(small_config());
  ASSERT_TRUE(plain);
  (*plain)->watch_goal(1, x.data());
  EXPECT_FALSE((*plain)->watching());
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

// What each place looks like: every node keeps a colour exemplar of a frame
// it learned from (the page's mosaic draws them); they follow the merges,
// go out as one JPEG, and a memory loaded from a file has none.
TEST(MemoryService, EachNodeKeepsAColourExemplarOfAFrameItLearned) {
  auto made = MemoryService::make(small_config(16));
  ASSERT_TRUE(made);
  MemoryService& s = **made;
  PerceptResult p;
  for (int round = 0; round < 4; ++round)
    for (int place = 0; place < 4; ++place) {
      const auto f = frame_of(place, static_cast<std::uint32_t>(round * 4 + place));
      ASSERT_TRUE(s.step(image(f), true, p));
    }
  // The colour of each place is in its node's exemplar: the channel it lifts is the brightest.
  for (int place = 0; place < 4; ++place) {
    const auto f = frame_of(place, 999);
    ASSERT_TRUE(s.step(image(f), false, p));
    const std::uint8_t* e = s.exemplar(p.best.node);
    ASSERT_NE(e, nullptr) << "place " << place;
    double sum[3] = {0, 0, 0};
    for (std::size_t k = 0; k < kExemplarBytes; ++k) sum[k % 3] += e[k];
    const int lifted = place % 3;
    for (int c = 0; c < 3; ++c)
      if (c != lifted) {
        EXPECT_GT(sum[lifted], sum[c] + 20.0 * kExemplarW * kExemplarH) << "place " << place << " channel " << c;
      }
  }
  EXPECT_EQ(s.exemplar(s.memory().node_count()), nullptr) << "no node, no exemplar";

  // A full memory merges: each node's exemplar is then one of the frames it
  // stands for, and the snapshot says which nodes have one.
  auto small = MemoryService::make(small_config(4));
  ASSERT_TRUE(small);
  for (int i = 0; i < 60; ++i) {
    const auto f = frame_of(i % 6, static_cast<std::uint32_t>(i));
    ASSERT_TRUE((*small)->step(image(f), true, p));
  }
  ViewSnapshot v = (*small)->make_view_snapshot();
  (*small)->fill_view(v);
  std::uint32_t with = 0;
  for (std::uint32_t i = 0; i < v.node_count; ++i) {
    EXPECT_EQ(v.has_exemplar[i] != 0, (*small)->exemplar(i) != nullptr) << i;
    with += v.has_exemplar[i];
  }
  EXPECT_GT(with, 0u);
  std::vector<std::uint8_t> jpeg;
  std::uint32_t cols = 0;
  ASSERT_TRUE(encode_exemplars(v, v.node_count, jpeg, 1 << 20, cols));
  EXPECT_EQ(cols, 2u);  // 4 nodes: 2 x 2 tiles
  EXPECT_FALSE(encode_exemplars(v, v.node_count, jpeg, 16, cols)) << "a JPEG that cannot fit is refused";

  // The memory file keeps no images: a loaded memory has no exemplars until it learns again.
  const std::string file = ::testing::TempDir() + "/exemplars.mem";
  ASSERT_TRUE(save_clusterer(file, s.memory()));
  ASSERT_TRUE(s.load(file));
  for (std::uint32_t i = 0; i < s.memory().node_count(); ++i) EXPECT_EQ(s.exemplar(i), nullptr) << i;
  std::remove(file.c_str());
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

// The whitening in the clustering's step: frames marked as the views after
// spins away and back (left, right, left, ...) make pairs; once
// memory.whiten_pairs of them are seen the map is estimated, the memory is
// mapped with it, and from then on every frame and goal image goes through
// it. The map is kept in the memory file and comes back with it; a file of
// a memory without a map (today's files) loads with none.
TEST(MemoryService, TheWhiteningStartsAfterItsPairsAndIsKeptInTheMemoryFile) {
  MemoryServiceConfig c = small_config(16);
  c.whiten.pairs = 6;
  auto made = MemoryService::make(c);
  ASSERT_TRUE(made);
  MemoryService& s = **made;
  PerceptResult p;
  // Not outcomes (the default): no pairs, however the frames come.
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(s.step(image(frame_of(i % 3, static_cast<std::uint32_t>(i))), true, p));
  EXPECT_EQ(s.whitener().pairs_seen(), 0u);
  EXPECT_FALSE(s.whitener().active());
  int turn = 1;
  for (int i = 0; i < 20 && !s.whitener().active(); ++i) {
    // Back and forth between two places; every second view is the first one again, with new noise.
    ASSERT_TRUE(s.step(image(frame_of(i % 2 == 0 ? 4 : 5, static_cast<std::uint32_t>(100 + i))), true, p, turn));
    turn = -turn;
  }
  ASSERT_TRUE(s.whitener().active());
  EXPECT_EQ(s.whitener().pairs_seen(), 6u);
  ASSERT_NE(s.memory().feature_map(), nullptr);
  EXPECT_TRUE(s.memory().feature_map()->isApprox(s.whitener().matrix()));
  // A goal image goes through the map as the frames do: the same picture
  // as a goal and as a frame finds the same node at the same distance.
  const auto g = frame_of(4, 1000);
  const Image gi = image(g);
  ASSERT_TRUE(s.step(gi, false, p));
  GoalRequest r = s.make_goal_request();
  s.prepare_goal(GoalKind::Image, 1, 0, &gi, r);
  const GoalAnswer a = s.answer(r);
  ASSERT_TRUE(a.valid);
  EXPECT_EQ(a.node, p.best.node);
  EXPECT_FLOAT_EQ(a.distance, p.best.distance);
  // Mapped, the cycle still allocates nothing.
  std::vector<std::vector<std::uint8_t>> frames;
  for (int i = 0; i < 20; ++i) frames.push_back(frame_of(i % 6, static_cast<std::uint32_t>(300 + i)));
  const long before = test::allocations();
  for (int i = 0; i < 100; ++i) {
    (void)s.step(image(frames[static_cast<std::size_t>(i % 20)]), i % 2 == 0, p, i % 3 - 1);
    (void)s.answer(r);
  }
  EXPECT_EQ(test::allocations() - before, 0) << "allocations in 100 mapped clustering steps";
  ASSERT_TRUE(s.step(image(frame_of(4, 999)), false, p));
  const std::uint32_t seen4 = p.best.node;
  // Saved and loaded: the map comes back, and the same frame finds the same node.
  const std::string file = "/tmp/engram-test-whiten-" + std::to_string(::getpid()) + ".mem";
  ASSERT_TRUE(save_clusterer(file, s.memory()));
  auto again = MemoryService::make(c);
  ASSERT_TRUE(again);
  ASSERT_TRUE((*again)->load(file));
  EXPECT_TRUE((*again)->whitener().active());
  ASSERT_NE((*again)->memory().feature_map(), nullptr);
  EXPECT_TRUE((*again)->memory().feature_map()->isApprox(s.whitener().matrix()));
  PerceptResult q;
  ASSERT_TRUE((*again)->step(image(frame_of(4, 999)), false, q));
  EXPECT_EQ(q.best.node, seen4);
  // A memory without a map writes the file it always wrote, and loads with none.
  auto plain = MemoryService::make(small_config(16));
  ASSERT_TRUE(plain);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE((*plain)->step(image(frame_of(i % 3, static_cast<std::uint32_t>(i))), true, p));
  ASSERT_TRUE(save_clusterer(file, (*plain)->memory()));
  auto read_plain = MemoryService::make(c);
  ASSERT_TRUE(read_plain);
  ASSERT_TRUE((*read_plain)->load(file));
  EXPECT_EQ((*read_plain)->memory().feature_map(), nullptr);
  EXPECT_FALSE((*read_plain)->whitener().active());
  (void)std::remove(file.c_str());
}

// A memory file whose map section is cut short or holds a non-finite value
// is refused with a message naming the file, never read half.
TEST(MemoryService, AMemoryFileWithADamagedMapIsRefused) {
  MemoryServiceConfig c = small_config(16);
  auto made = MemoryService::make(c);
  ASSERT_TRUE(made);
  MemoryService& s = **made;
  PerceptResult p;
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(s.step(image(frame_of(i % 3, static_cast<std::uint32_t>(i))), true, p));
  const int D = s.features().dims();
  Eigen::MatrixXf bad = Eigen::MatrixXf::Identity(D, D);
  bad(2, 3) = std::numeric_limits<float>::infinity();
  s.memory().transform_prototypes(Eigen::MatrixXf::Identity(D, D));  // a map: the file gets its section
  auto payload = s.memory().serialize();
  // Cut the last value off: the map section is short.
  std::vector<char> cut(payload.begin(), payload.end() - 4);
  auto fresh = MemoryService::make(c);
  ASSERT_TRUE(fresh);
  auto st = (*fresh)->memory().deserialize(cut, "memory file m.mem");
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("m.mem"), std::string::npos) << st.error().message;
  // A non-finite value in the map.
  std::vector<char> inf = payload;
  const float v = std::numeric_limits<float>::infinity();
  std::memcpy(inf.data() + inf.size() - 4, &v, 4);
  st = (*fresh)->memory().deserialize(inf, "memory file m.mem");
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("feature map holds a non-finite value"), std::string::npos) << st.error().message;
  EXPECT_EQ((*fresh)->memory().feature_map(), nullptr);
}

// Which frames are the views after an action: the first frame captured
// after the action finished, once; after a gap in the commands, turn 0.
// engram-clustering's memory file: copies offered by the cycle are saved by
// a saver thread, the last one at shutdown, and a fresh service loads it.
TEST(MemoryFile, WhatTheCycleLearnedIsSavedAtShutdownAndLoadsBack) {
  const std::string path = ::testing::TempDir() + "engram_memory_file_" + std::to_string(::getpid()) + ".mem";
  std::remove(path.c_str());
  auto made = MemoryService::make(small_config());
  ASSERT_TRUE(made);
  MemoryService& s = **made;
  MemoryFile file;
  file.start(s, path);
  PerceptResult p;
  for (int round = 0; round < 3; ++round)
    for (int place = 0; place < 4; ++place) {
      const auto f = frame_of(place, static_cast<std::uint32_t>(round * 10 + place));
      ASSERT_TRUE(s.step(image(f), true, p));
      file.offer(s);  // the cycle's part; the saver thread writes it
    }
  // What offer() does in the cycle, a copy into a clusterer of the same
  // configuration, allocates nothing. Counted on this thread only: the saver
  // thread may still be writing an earlier copy (CI's TSan build saw it).
  auto copy = make_clusterer(s.config().clusterer, s.features().dims(), s.features().tag());
  ASSERT_TRUE(copy);
  const long before = engram::test::allocations_on_this_thread();
  copy.value()->copy_state_from(s.memory());
  EXPECT_EQ(engram::test::allocations_on_this_thread() - before, 0);
  EXPECT_EQ(copy.value()->node_count(), s.memory().node_count());
  file.stop_and_save(s);
  file.report();
  auto again = MemoryService::make(small_config());
  ASSERT_TRUE(again);
  ASSERT_TRUE((*again)->load(path));
  EXPECT_EQ((*again)->memory().node_count(), s.memory().node_count());
  EXPECT_EQ((*again)->memory().steps(), s.memory().steps());
  std::remove(path.c_str());

  MemoryFile none;  // no file name: nothing is saved, nothing fails
  none.start(s, "");
  none.offer(s);
  none.stop_and_save(s);
}

TEST(OutcomeViews, TheFirstFrameAfterAnActionFinishedIsItsOutcome) {
  OutcomeViews o;
  EXPECT_EQ(o.frame(100), OutcomeViews::kNotAnOutcome);  // no action yet
  o.actuator(1, 1, false, 0);                              // spin left, not done
  EXPECT_EQ(o.frame(200), OutcomeViews::kNotAnOutcome);
  o.actuator(1, 1, true, 250);                             // done at 250
  EXPECT_EQ(o.frame(240), OutcomeViews::kNotAnOutcome);    // captured before it finished
  EXPECT_EQ(o.frame(260), 1);
  EXPECT_EQ(o.frame(270), OutcomeViews::kNotAnOutcome);    // only the first
  o.actuator(1, 1, true, 250);                             // the same state again: nothing new
  EXPECT_EQ(o.frame(280), OutcomeViews::kNotAnOutcome);
  o.actuator(2, -1, true, 300);
  EXPECT_EQ(o.frame(310), -1);
  o.actuator(4, 1, true, 400);                             // command 3's outcome was never seen
  EXPECT_EQ(o.frame(410), 0);
  o.actuator(5, -1, true, 500);
  EXPECT_EQ(o.frame(510), -1);
}
