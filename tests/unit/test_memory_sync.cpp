// MemorySync: merges in order are applied; a gap, or a clustering that
// restarted from another memory, makes the planner forget its chain; a
// restart from the same memory does not; merges of a process whose
// memory/info has not come yet wait for it; a capacity that differs is
// refused. And DecisionCycle::forget_memory empties the chain.
#include "engram/planner/memory_sync.hpp"

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "engram/planner/chain_rollback.hpp"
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
  // The chain goes back to version 102 (ChainRollback) or, where it cannot, is forgotten.
  ASSERT_TRUE(s.info(11, 64, 102, 102, false, v));
  EXPECT_EQ(v, V::Rollback);
  EXPECT_EQ(s.rollback_to(), 102u);
  EXPECT_EQ(s.rollback_from(), 106u);
  EXPECT_EQ(s.rollbacks(), 1u);
  EXPECT_EQ(s.forgotten(), 0u);
  s.rollback_failed();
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
  EXPECT_EQ(s.merge(8, 1, 5, 200), V::Rollback);  // it started from version 4, the planner had 1
  EXPECT_EQ(s.rollback_to(), 4u);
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
  EXPECT_EQ(v, V::Rollback);  // to a version newer than the one followed: ChainRollback cannot
  EXPECT_GT(newer.rollback_to(), newer.rollback_from());
  MemorySync older(64);  // from an older save: it lost what the planner followed
  older.resume(growing);
  ASSERT_TRUE(older.info(9, 64, 25, 25, 0, 25, false, v));
  EXPECT_EQ(v, V::Rollback);
  EXPECT_EQ(older.rollback_to(), 25u);
  EXPECT_EQ(older.rollback_from(), 30u);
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

// ChainRollback: a clustering restarted from its memory file of version V
// brings the planner's chain back to what it was at V, not to nothing.
namespace {
// Whether two chains hold the same transitions.
bool same_chain(const MarkovChain& a, const MarkovChain& b) {
  if (a.nodes() != b.nodes() || a.actions() != b.actions()) return false;
  for (std::uint32_t i = 0; i < a.nodes(); ++i)
    for (std::uint32_t x = 0; x < a.actions(); ++x) {
      if (a.total(i, x) != b.total(i, x)) return false;
      for (const Successor& s : a.successors(i, x))
        if (b.count(i, x, s.node) != s.count) return false;
    }
  return true;
}
void learn(MarkovChain& c, std::uint32_t seed) {
  for (std::uint32_t k = 0; k < 20; ++k) c.record((seed + k) % 8, k % 3, (seed + 3 * k + 1) % 8);
}
}  // namespace

TEST(ChainRollback, ARestartFromAFileGoesBackToTheChainAsItWasThen) {
  const ChainConfig cfg{8, 3, 8};
  MarkovChain live(cfg), out(cfg);
  ChainRollback rb(cfg);
  learn(live, 1);
  rb.saved(10, live);  // file of version 10 on disk: base A
  const MarkovChain at10 = live;
  live.merge(2, 5, 7), rb.merged(11, 2, 5, 7);  // merge 1 of the memory, version 11
  MarkovChain at11 = at10;
  at11.merge(2, 5, 7);
  learn(live, 2);
  live.merge(0, 3, 6), rb.merged(12, 0, 3, 6);
  rb.saved(12, live);  // file of version 12: base B
  const MarkovChain at12 = live;
  learn(live, 3);
  live.merge(1, 4, 5), rb.merged(13, 1, 4, 5);
  learn(live, 4);
  EXPECT_EQ(rb.bases(), 2u);

  // Restarted from file 12: base B as it was; merge 13 never happened.
  // A goal at id 5 (a node that came after merge 13, (1, 4, 5), emptied
  // it) did not exist at version 12; id 0 is the same node.
  out = live;
  std::uint32_t gone = 5, same = 0;
  MarkovChain again = live;
  ASSERT_TRUE(rb.restore(12, 13, out, &gone));
  EXPECT_EQ(gone, engram::clustering::kNoNode);
  ChainRollback rb2(cfg);
  rb2.saved(12, at12);
  rb2.merged(13, 1, 4, 5);
  ASSERT_TRUE(rb2.restore(12, 13, again, &same));
  EXPECT_EQ(same, 0u);
  EXPECT_TRUE(same_chain(out, at12));
  EXPECT_EQ(rb.replayed(), 0u);
  EXPECT_EQ(rb.dropped(), 1u);
  EXPECT_GT(rb.base_transitions(), 0u);
}

TEST(ChainRollback, AFileNewerThanTheLastBaseIsTheOlderBaseWithTheLoggedMergesUpToIt) {
  const ChainConfig cfg{8, 3, 8};
  MarkovChain live(cfg), out(cfg);
  ChainRollback rb(cfg);
  learn(live, 1);
  rb.saved(10, live);
  MarkovChain expected = live;
  live.merge(2, 5, 7), rb.merged(11, 2, 5, 7);
  expected.merge(2, 5, 7);
  live.merge(0, 3, 6), rb.merged(12, 0, 3, 6);
  rb.saved(12, live);  // announced late: taken after merge 12 ...
  // ... but the file a crash left is version 11 (saved between the merges):
  // base B holds merge 12, so base A and merge 11 make it.
  out = live;
  std::uint32_t goal = 3;  // merge 12 (0, 3, 6) put node 6 at id 3: it was 6 at version 11
  ASSERT_TRUE(rb.restore(11, 12, out, &goal));
  EXPECT_TRUE(same_chain(out, expected));
  EXPECT_EQ(goal, 6u);
  EXPECT_EQ(rb.replayed(), 1u);
  EXPECT_EQ(rb.dropped(), 1u);
  EXPECT_EQ(rb.bases(), 1u) << "base B held a merge that never happened";

  // The restarted memory merges on (versions after 11 again): a second
  // restart, from its first file, goes back through the same lineage.
  live = out;
  live.merge(1, 4, 7), rb.merged(12, 1, 4, 7);
  rb.saved(12, live);
  const MarkovChain second = live;
  learn(live, 5);
  out = live;
  ASSERT_TRUE(rb.restore(12, 12, out));
  EXPECT_TRUE(same_chain(out, second));
}

TEST(ChainRollback, ABaseThatLearnedFromANodeNewerThanTheFileIsNotUsed) {
  const ChainConfig cfg{8, 3, 8};
  MarkovChain live(cfg), out(cfg);
  ChainRollback rb(cfg);
  learn(live, 1);
  rb.seen(10);
  rb.saved(10, live);  // base A, version 10
  const MarkovChain at10 = live;
  rb.seen(14);  // a percept of version 14: a node made after file 12
  learn(live, 2);
  rb.saved(12, live);  // base B, version 14
  out = live;
  ASSERT_TRUE(rb.restore(12, 14, out));
  EXPECT_TRUE(same_chain(out, at10)) << "base B names a node the restarted memory does not have";
  EXPECT_EQ(rb.bases(), 1u);
}

TEST(ChainRollback, WhatItCannotCoverLeavesTheChainAsItIs) {
  const ChainConfig cfg{8, 3, 8};
  MarkovChain live(cfg);
  learn(live, 1);
  const MarkovChain before = live;
  MarkovChain out = live;
  {
    ChainRollback rb(cfg);  // no file announced yet: no base
    EXPECT_FALSE(rb.restore(5, 10, out));
  }
  {
    ChainRollback rb(cfg);
    rb.saved(10, live);
    EXPECT_FALSE(rb.restore(12, 11, out)) << "a file newer than the memory followed";
    EXPECT_TRUE(rb.restore(10, 11, out));
    rb.clear();  // the chain was forgotten
    EXPECT_FALSE(rb.restore(10, 11, out));
  }
  {
    ChainRollback rb(cfg, 2);  // a log of two merges
    rb.saved(10, live);
    rb.merged(11, 2, 5, 7), rb.merged(12, 0, 3, 6), rb.merged(13, 1, 4, 5);
    EXPECT_FALSE(rb.restore(12, 13, out)) << "merge 11 left the log";
  }
  EXPECT_TRUE(same_chain(out, before));
}

TEST(ChainRollback, BasesAndRestoresAllocateNothing) {
  const ChainConfig cfg{64, 3, 16};
  MarkovChain live(cfg), out(cfg);
  ChainRollback rb(cfg, 64);
  for (std::uint32_t k = 0; k < 500; ++k) live.record(k % 64, k % 3, (k * 7) % 64);
  const long before = engram::test::allocations_on_this_thread();
  for (std::uint64_t v = 1; v <= 40; ++v) {
    if (v % 10 == 0) rb.saved(v, live);
    live.merge(1, 2, 63), rb.merged(v, 1, 2, 63);
  }
  EXPECT_TRUE(rb.restore(35, 40, out));
  EXPECT_EQ(engram::test::allocations_on_this_thread() - before, 0);
}
