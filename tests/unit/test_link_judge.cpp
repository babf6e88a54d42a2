// LinkJudge: when a link counts as silent, from counts alone.
#include "engram/runtime/link_health.hpp"

#include <gtest/gtest.h>

using engram::rt::LinkJudge;
using V = LinkJudge::Verdict;

namespace {
constexpr std::int64_t kS = 1'000'000'000;
}

TEST(LinkJudge, ALinkThatHearsIsNeverSilent) {
  LinkJudge j(3 * kS, 3);
  EXPECT_EQ(j.judge(0, 0, 0), V::Quiet);  // the first look only sets the baseline
  for (int t = 1; t <= 20; ++t) EXPECT_EQ(j.judge(static_cast<std::uint64_t>(t), static_cast<std::uint64_t>(10 * t), t * kS), V::Hearing);
}

TEST(LinkJudge, SilentOnlyAfterTheTimeAndTheSamplesBoth) {
  LinkJudge j(3 * kS, 3);
  j.judge(5, 100, 0);
  EXPECT_EQ(j.judge(5, 101, 1 * kS), V::Quiet);
  EXPECT_EQ(j.judge(5, 102, 2 * kS), V::Quiet);
  EXPECT_EQ(j.judge(5, 102, 3 * kS), V::Quiet) << "3 s passed, but only 2 samples were written";
  EXPECT_EQ(j.judge(5, 103, 4 * kS), V::Silent);
  EXPECT_EQ(j.quiet_ns(4 * kS), 4 * kS);
  EXPECT_EQ(j.written_meanwhile(103), 3u);
}

TEST(LinkJudge, AWriterThatWritesNothingLeavesItQuiet) {
  LinkJudge j(1 * kS, 1);
  j.judge(0, 7, 0);
  for (int t = 1; t < 100; ++t) EXPECT_EQ(j.judge(0, 7, t * kS), V::Quiet);  // idle: no command, no fault
}

TEST(LinkJudge, AWriterThatStartedAgainCountsFromItsNewStart) {
  LinkJudge j(1 * kS, 3);
  j.judge(0, 500, 0);
  EXPECT_EQ(j.judge(0, 2, 2 * kS), V::Quiet);  // restarted: its count began anew, not -498
  EXPECT_EQ(j.judge(0, 4, 3 * kS), V::Quiet);
  EXPECT_EQ(j.judge(0, 5, 4 * kS), V::Silent);
}

TEST(LinkJudge, RestartAsksForFreshEvidence) {
  LinkJudge j(2 * kS, 2);
  j.judge(0, 0, 0);
  ASSERT_EQ(j.judge(0, 10, 3 * kS), V::Silent);
  j.restart(10, 3 * kS);  // the reader was made anew
  EXPECT_EQ(j.judge(0, 11, 4 * kS), V::Quiet);
  EXPECT_EQ(j.judge(0, 20, 4 * kS + 1), V::Quiet) << "samples enough, time not";
  EXPECT_EQ(j.judge(0, 20, 5 * kS), V::Silent);
  EXPECT_EQ(j.judge(1, 21, 6 * kS), V::Hearing);
}
