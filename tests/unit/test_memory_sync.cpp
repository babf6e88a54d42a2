// MemorySync: merges in order are applied; a gap, or a clustering that
// restarted from another memory, makes the planner forget its chain; a
// restart from the same memory does not; merges of a process whose
// memory/info has not come yet wait for it; a capacity that differs is
// refused. And DecisionCycle::forget_memory empties the chain.
#include "engram/planner/memory_sync.hpp"

#include <gtest/gtest.h>

#include "engram/planner/decision_cycle.hpp"

using namespace engram::planner;
using V = MemorySync::Verdict;

TEST(MemorySync, MergesInOrderAreAppliedAndAGapIsForgotten) {
  MemorySync s(64);
  V v;
  ASSERT_TRUE(s.info(7, 64, 100, 100, false, v));
  EXPECT_EQ(v, V::Apply);
  EXPECT_EQ(s.merge(7, 1, 101, 0), V::Apply);
  EXPECT_EQ(s.merge(7, 2, 102, 0), V::Apply);
  EXPECT_EQ(s.merge(7, 4, 104, 0), V::Forget);  // merge 3 was lost
  EXPECT_EQ(s.last_reason(), MemorySync::Reason::Gap);
  EXPECT_EQ(s.gap_expected(), 3u);
  EXPECT_EQ(s.gap_got(), 4u);
  EXPECT_EQ(s.merge(7, 5, 105, 0), V::Apply);  // in order again
  EXPECT_EQ(s.forgotten(), 1u);
}

TEST(MemorySync, ARestartFromTheSameMemoryGoesOnAndFromAnOlderOneForgets) {
  MemorySync s(64);
  V v;
  ASSERT_TRUE(s.info(7, 64, 100, 100, false, v));
  EXPECT_EQ(s.merge(7, 1, 101, 0), V::Apply);
  EXPECT_EQ(s.merge(7, 2, 102, 0), V::Apply);
  // The clustering restarts and loads the file it saved after merge 2:
  // same ids; its merges count from 1 again.
  ASSERT_TRUE(s.info(9, 64, 102, 102, false, v));
  EXPECT_EQ(v, V::Apply);
  EXPECT_EQ(s.merge(9, 1, 103, 0), V::Apply);
  // New nodes (no merge) move its version on; memory/info says so.
  ASSERT_TRUE(s.info(9, 64, 102, 106, false, v));
  EXPECT_EQ(v, V::Apply);
  // It stops cleanly, saving version 106, and comes back from that file.
  ASSERT_TRUE(s.info(10, 64, 106, 106, false, v));
  EXPECT_EQ(v, V::Apply);
  // It restarts again, from a file saved before merge 1 of process 9.
  ASSERT_TRUE(s.info(11, 64, 102, 102, false, v));
  EXPECT_EQ(v, V::Forget);
  EXPECT_EQ(s.last_reason(), MemorySync::Reason::Restarted);
  EXPECT_EQ(s.merge(11, 1, 103, 0), V::Apply);
  EXPECT_EQ(s.forgotten(), 1u);
}

TEST(MemorySync, MergesOfAProcessNotYetAnnouncedWaitForItsInfo) {
  MemorySync s(64, 1'000'000'000);
  V v;
  ASSERT_TRUE(s.info(7, 64, 0, 0, false, v));
  EXPECT_EQ(s.merge(7, 1, 1, 0), V::Apply);
  EXPECT_EQ(s.merge(8, 1, 5, 100), V::Wait);  // a new process: its memory/info first
  ASSERT_TRUE(s.info(8, 64, 4, 4, true, v));      // merges queued: checked when the merge is taken
  EXPECT_EQ(v, V::Apply);
  EXPECT_EQ(s.merge(8, 1, 5, 200), V::Forget);  // it started from version 4, the planner had 1
  // A process that never announces itself is taken after the wait.
  EXPECT_EQ(s.merge(12, 1, 6, 1'000), V::Wait);
  EXPECT_EQ(s.merge(12, 1, 6, 2'000'000'000), V::Apply);
}

TEST(MemorySync, ACapacityThatDiffersIsRefused) {
  MemorySync s(1024);
  V v;
  EXPECT_FALSE(s.info(7, 512, 0, 0, false, v));
  EXPECT_EQ(s.last_reason(), MemorySync::Reason::CapacityDiffers);
  EXPECT_EQ(s.info_capacity(), 512u);
}

TEST(MemorySync, ForgettingTheMemoryEmptiesTheChainAndTheGoal) {
  DecisionCycleConfig cfg;
  cfg.chain = {8, 3, 4};
  DecisionCycle dc(cfg);
  dc.apply_merge(1, 2, 7);
  for (int k = 0; k < 5; ++k) dc.chain().record(0, 0, 1);
  dc.set_goal(3);
  ASSERT_GT(dc.chain().transitions(), 0u);
  dc.forget_memory();
  EXPECT_EQ(dc.chain().transitions(), 0u);
  EXPECT_EQ(dc.chain().total(0, 0), 0u);
  EXPECT_EQ(dc.goal(), engram::clustering::kNoNode);
}
