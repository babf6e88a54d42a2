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

// A planner restarted with its chain file resumes from the identity saved
// with it. info(instance, capacity, loaded, version, merge_seq, node_count, queued, verdict).
TEST(MemorySync, ARestartedPlannerGoesOnIfNoMergeCameWhileItWasAway) {
  MemorySync before(64);
  V v;
  ASSERT_TRUE(before.info(7, 64, 10, 10, 0, 64, false, v));
  ASSERT_EQ(before.merge(7, 1, 11, 0), V::Apply);
  ASSERT_EQ(before.merge(7, 2, 12, 0), V::Apply);
  const MemoryIdentity saved = before.followed();
  EXPECT_TRUE(saved.known);
  EXPECT_EQ(saved.instance, 7u);
  EXPECT_EQ(saved.merge_seq, 2u);
  EXPECT_EQ(saved.version, 12u);

  MemorySync same(64);  // the clustering made no merge meanwhile
  same.resume(saved);
  ASSERT_TRUE(same.info(7, 64, 10, 12, 2, 64, false, v));
  EXPECT_EQ(v, V::Apply);
  EXPECT_EQ(same.merge(7, 3, 13, 0), V::Apply);
  EXPECT_EQ(same.forgotten(), 0u);

  MemorySync missed(64);  // merges 3 and 4 went out while the planner was down, and the journal never replays them
  missed.resume(saved);
  ASSERT_TRUE(missed.info(7, 64, 10, 14, 4, 64, false, v));
  EXPECT_EQ(v, V::Apply) << "waits for memory/merge's journal first";
  EXPECT_TRUE(missed.replaying());
  EXPECT_EQ(missed.tick(1'000'000'000), V::Apply);
  EXPECT_EQ(missed.tick(2'500'000'000), V::Apply);
  EXPECT_EQ(missed.tick(3'100'000'000), V::Forget) << "2 s without the replay";
  EXPECT_EQ(missed.last_reason(), MemorySync::Reason::MissedWhileAway);
  EXPECT_EQ(missed.gap_expected(), 3u);
  EXPECT_EQ(missed.gap_got(), 4u);

  MemorySync queued(64);  // the first merge it gets is 4: 3 was missed
  queued.resume(saved);
  ASSERT_TRUE(queued.info(7, 64, 10, 14, 4, 64, true, v));
  EXPECT_EQ(v, V::Apply);
  EXPECT_EQ(queued.merge(7, 4, 14, 0), V::Forget);
  EXPECT_EQ(queued.last_reason(), MemorySync::Reason::Gap);

  MemorySync caught_up(64);  // queued merges that continue the saved seq are applied
  caught_up.resume(saved);
  ASSERT_TRUE(caught_up.info(7, 64, 10, 13, 3, 64, true, v));
  EXPECT_EQ(caught_up.merge(7, 3, 13, 0), V::Apply);
  EXPECT_EQ(caught_up.forgotten(), 0u);
}

TEST(MemorySync, AFullMemoryThatNeverMergedKeepsARestartedPlannersChain) {
  MemorySync before(64);
  V v;
  ASSERT_TRUE(before.info(7, 64, 10, 10, 0, 64, false, v));  // full, no merge made (yet)
  const MemoryIdentity saved = before.followed();
  ASSERT_TRUE(saved.known);
  EXPECT_EQ(saved.merge_seq, 0u);

  MemorySync same(64);  // restarted; the clustering still made no merge
  same.resume(saved);
  ASSERT_TRUE(same.info(7, 64, 10, 10, 0, 64, false, v));
  EXPECT_EQ(v, V::Apply);
  EXPECT_FALSE(same.replaying());
  EXPECT_EQ(same.forgotten(), 0u);

  MemorySync merged(64);  // it merged meanwhile, and nothing says from where: forget
  merged.resume(saved);
  ASSERT_TRUE(merged.info(7, 64, 10, 12, 2, 64, false, v));
  EXPECT_EQ(v, V::Forget);
  EXPECT_EQ(merged.last_reason(), MemorySync::Reason::MissedWhileAway);
}

TEST(MemorySync, ARestartedPlannerTakesTheMergesItMissedFromTheJournalAndSkipsThoseItHad) {
  MemorySync before(64);
  V v;
  ASSERT_TRUE(before.info(7, 64, 10, 10, 0, 64, false, v));
  for (std::uint64_t s = 1; s <= 5; ++s) ASSERT_EQ(before.merge(7, s, 10 + s, 0), V::Apply);
  const MemoryIdentity saved = before.followed();  // after merge 5

  MemorySync after(64);
  after.resume(saved);
  // memory/info first: merges up to 8 were made while the planner was away.
  ASSERT_TRUE(after.info(7, 64, 10, 18, 8, 64, false, v));
  EXPECT_EQ(v, V::Apply);
  EXPECT_TRUE(after.replaying());
  // The journal replays the last merges, 2 to 8: those it had are skipped,
  // the missed ones applied in order, and nothing is forgotten.
  for (std::uint64_t s = 2; s <= 5; ++s) EXPECT_EQ(after.merge(7, s, 10 + s, 0), V::Skip) << s;
  EXPECT_FALSE(after.caught_up(7, 8));
  for (std::uint64_t s = 6; s <= 8; ++s) EXPECT_EQ(after.merge(7, s, 10 + s, 0), V::Apply) << s;
  EXPECT_FALSE(after.replaying());
  EXPECT_EQ(after.tick(10'000'000'000), V::Apply);
  EXPECT_EQ(after.forgotten(), 0u);
  EXPECT_TRUE(after.caught_up(7, 8));
  EXPECT_EQ(after.merge(7, 9, 19, 0), V::Apply);
  // A merge lost for good is still a gap.
  EXPECT_EQ(after.merge(7, 11, 21, 0), V::Forget);
  EXPECT_EQ(after.last_reason(), MemorySync::Reason::Gap);
}

TEST(MemorySync, ARestartedPlannerChecksARestartedClusteringByItsVersion) {
  const MemoryIdentity merged{true, 7, 5, 40};   // followed a full memory (it merged)
  const MemoryIdentity growing{true, 7, 0, 30};  // followed a memory that never merged
  V v;
  MemorySync same(64);  // restarted from the very version followed
  same.resume(merged);
  ASSERT_TRUE(same.info(9, 64, 40, 40, 0, 64, false, v));
  EXPECT_EQ(v, V::Apply);
  MemorySync newer(64);  // from a later save of a full memory: it merged since
  newer.resume(merged);
  ASSERT_TRUE(newer.info(9, 64, 42, 42, 0, 64, false, v));
  EXPECT_EQ(v, V::Forget);
  EXPECT_EQ(newer.last_reason(), MemorySync::Reason::Restarted);
  MemorySync older(64);  // from an older save: it lost what the planner followed
  older.resume(growing);
  ASSERT_TRUE(older.info(9, 64, 25, 25, 0, 25, false, v));
  EXPECT_EQ(v, V::Forget);
  MemorySync grew(64);  // a memory that is not full only grew: its ids hold
  grew.resume(growing);
  ASSERT_TRUE(grew.info(9, 64, 33, 33, 0, 33, false, v));
  EXPECT_EQ(v, V::Apply);
  EXPECT_EQ(grew.forgotten(), 0u);
  MemorySync unknown(64);  // a chain file of an older engram: taken as it is, as before
  unknown.resume(MemoryIdentity{});
  ASSERT_TRUE(unknown.info(9, 64, 99, 99, 0, 64, false, v));
  EXPECT_EQ(v, V::Apply);
}

TEST(MemorySync, TheIdentityIsSavedWithTheChainAndAnOlderFileHasNone) {
  const std::string path = ::testing::TempDir() + "engram_chain_identity.bin";
  MarkovChain c(ChainConfig{8, 3, 4});
  c.record(0, 1, 2);
  const MemoryIdentity id{true, 0x1234567890abcdefULL, 17, 99};
  ASSERT_TRUE(save_chain(path, c, &id));
  MarkovChain back(ChainConfig{8, 3, 4});
  MemoryIdentity got;
  ASSERT_TRUE(load_chain(path, back, &got));
  EXPECT_TRUE(got.known);
  EXPECT_EQ(got.instance, id.instance);
  EXPECT_EQ(got.merge_seq, 17u);
  EXPECT_EQ(got.version, 99u);
  EXPECT_EQ(back.transitions(), 1u);
  ASSERT_TRUE(save_chain(path, c));  // as an older engram wrote it: no identity
  got = MemoryIdentity{true, 1, 1, 1};
  ASSERT_TRUE(load_chain(path, back, &got));
  EXPECT_FALSE(got.known);
  std::remove(path.c_str());
}

// A percept classified after merges the planner has not applied yet names
// nodes by their new ids: it waits for them.
TEST(MemorySync, APerceptAheadOfTheMergesAppliedIsNotCaughtUp) {
  MemorySync s(64);
  V v;
  ASSERT_TRUE(s.info(7, 64, 10, 10, 0, 64, false, v));
  EXPECT_TRUE(s.caught_up(7, 3)) << "no merge of process 7 seen yet: nothing to wait for";
  ASSERT_EQ(s.merge(7, 1, 11, 0), V::Apply);
  EXPECT_TRUE(s.caught_up(7, 0));
  EXPECT_TRUE(s.caught_up(7, 1));
  EXPECT_FALSE(s.caught_up(7, 2)) << "merge 2 is still on its way";
  ASSERT_EQ(s.merge(7, 2, 12, 0), V::Apply);
  EXPECT_TRUE(s.caught_up(7, 2));
  EXPECT_TRUE(s.caught_up(9, 50)) << "another process: not the ids followed, nothing to wait for";
  EXPECT_TRUE(s.caught_up(0, 50)) << "a percept without an identity (an older clustering)";
}
