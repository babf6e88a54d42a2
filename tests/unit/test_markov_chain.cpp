#include "engram/planner/markov_chain.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace engram::planner;

TEST(MarkovChain, CountsAndProbabilities) {
  MarkovChain c({4, 2, 4});
  EXPECT_TRUE(c.record(0, 0, 1));
  EXPECT_TRUE(c.record(0, 0, 1));
  EXPECT_TRUE(c.record(0, 0, 2));
  EXPECT_EQ(c.count(0, 0, 1), 2u);
  EXPECT_EQ(c.total(0, 0), 3u);
  EXPECT_DOUBLE_EQ(c.probability(0, 0, 1), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(c.probability(0, 1, 1), 0.0);  // action never tried
  for (const auto& s : c.successors(0, 0)) EXPECT_NEAR(s.cost, -std::log(c.probability(0, 0, s.node)), 1e-6);
  EXPECT_FALSE(c.record(4, 0, 1));  // out of range: refused
  EXPECT_FALSE(c.record(0, 2, 1));
  EXPECT_EQ(c.transitions(), 3u);
}

TEST(MarkovChain, BoundedRowForgetsLeastCounted) {
  MarkovChain c({8, 1, 2});
  c.record(0, 0, 1);
  c.record(0, 0, 1);
  c.record(0, 0, 2);
  c.record(0, 0, 3);  // row full: forgets 2 (count 1)
  EXPECT_EQ(c.count(0, 0, 2), 0u);
  EXPECT_EQ(c.count(0, 0, 3), 1u);
  EXPECT_EQ(c.total(0, 0), 3u);
  EXPECT_DOUBLE_EQ(c.probability(0, 0, 1) + c.probability(0, 0, 3), 1.0);
}

TEST(MarkovChain, MergeSumsRowsAndColumns) {
  MarkovChain c({4, 1, 8});
  c.record(0, 0, 2);
  c.record(0, 0, 3);
  c.record(2, 0, 0);
  c.record(3, 0, 0);
  c.record(3, 0, 3);
  c.merge(2, 3, 3);  // 3 into 2, nothing moves
  EXPECT_EQ(c.count(0, 0, 2), 2u);
  EXPECT_EQ(c.total(0, 0), 2u);
  EXPECT_EQ(c.count(2, 0, 0), 2u);
  EXPECT_EQ(c.count(2, 0, 2), 1u);  // 3's self-loop
  EXPECT_EQ(c.total(3, 0), 0u);
}
