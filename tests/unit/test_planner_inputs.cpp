// What engram-planner's DDS glue decides, tested without DDS: a percept
// held until its merges are applied, repeated stops held back, and why the
// memory's ids changed, in words.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "engram/planner/memory_sync.hpp"
#include "engram/planner/percept_hold.hpp"

using namespace engram::planner;

TEST(PerceptHold, APerceptAheadOfItsMergesWaitsForThemThenGoes) {
  PerceptHold h;
  EXPECT_FALSE(h.release(true, 0));  // nothing held
  h.arrived(1000);
  EXPECT_FALSE(h.release(false, 1000));  // ahead of the merges: held
  EXPECT_EQ(h.waited(), 1u);
  EXPECT_FALSE(h.release(false, 5'000'000));
  EXPECT_TRUE(h.release(true, 6'000'000));  // caught up
  EXPECT_FALSE(h.held());
  EXPECT_EQ(h.timed_out(), 0u);
}

TEST(PerceptHold, AHeldPerceptGoesAfterTheHoldEvenWhenTheMergeNeverCame) {
  PerceptHold h;
  h.arrived(0);
  h.arrived(PerceptHold::kHoldNs / 2);  // a newer one: the hold still counts from the first
  EXPECT_FALSE(h.release(false, PerceptHold::kHoldNs - 1));
  EXPECT_TRUE(h.release(false, PerceptHold::kHoldNs));
  EXPECT_EQ(h.timed_out(), 1u);
}

TEST(PerceptHold, ReleasingDoesNotAllocate) {
  PerceptHold h;
  const long before = engram::test::allocations();
  for (std::int64_t t = 0; t < 1000; ++t) {
    h.arrived(t * 1000);
    (void)h.release(t % 3 == 0, t * 1000);
  }
  EXPECT_EQ(engram::test::allocations() - before, 0);
}

TEST(CommandThrottle, ARepeatedStopGoesOnlyAsTheKeepalive) {
  CommandThrottle t;
  Decision stop;
  stop.action = Action::Stop;
  stop.source = Source::Autonomous;
  Decision fwd = stop;
  fwd.action = Action::Forward;
  EXPECT_TRUE(t.send(fwd, 0));
  EXPECT_TRUE(t.send(stop, 1));  // the first stop after a move
  EXPECT_FALSE(t.send(stop, 2));  // says nothing new
  EXPECT_FALSE(t.send(stop, CommandThrottle::kKeepaliveNs));
  EXPECT_TRUE(t.send(stop, 1 + CommandThrottle::kKeepaliveNs));  // the keepalive
  Decision op = stop;
  op.source = Source::Operator;
  EXPECT_TRUE(t.send(op, 2 + CommandThrottle::kKeepaliveNs));  // an operator's stop always goes
  Decision help = stop;
  help.help = HelpReason::NoPath;
  EXPECT_TRUE(t.send(help, 3 + CommandThrottle::kKeepaliveNs));
  Decision reached = stop;
  reached.goal_reached = true;
  EXPECT_TRUE(t.send(reached, 4 + CommandThrottle::kKeepaliveNs));
  EXPECT_TRUE(t.send(fwd, 5 + CommandThrottle::kKeepaliveNs));
}

TEST(MemorySync, EveryReasonForAResyncIsSaidInWords) {
  EXPECT_EQ(MemorySync::explain(MemorySync::Reason::Gap, 344, 449), "merge 344 expected, merge 449 came");
  EXPECT_EQ(MemorySync::explain(MemorySync::Reason::MissedWhileAway, 3, 9),
            "merges 3 to 9 were made while the planner was not running");
  EXPECT_EQ(MemorySync::explain(MemorySync::Reason::Restarted, 0, 0), "the clustering restarted from another memory");
  EXPECT_NE(MemorySync::explain(MemorySync::Reason::CapacityDiffers, 0, 0).find("capacity"), std::string::npos);
}
