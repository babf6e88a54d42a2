// The features' whitening from spin-away-and-back pairs: which views pair,
// what the map does to a direction in which views of one place vary, and
// the errors.
#include <gtest/gtest.h>

#include <random>

#include "alloc_counter.hpp"
#include "engram/clustering/bsoc.hpp"
#include "engram/clustering/whitener.hpp"

using namespace engram::clustering;

namespace {
constexpr int kLeft = 1, kRight = -1, kNone = 0;
}

// Views v0, v1, v2 with turns (none, left, right): v2 came back to v0's
// place, so (v0, v2) is a pair. Left then left is not, nor a move between.
TEST(Whitener, PairsAViewWithTheOneBeforeTheLastWhenTheTurnsUndoEachOther) {
  Whitener w(2, WhitenConfig{3, 0.1, 0.0});
  const float a[2] = {0, 0}, b[2] = {5, 5}, c[2] = {1, 0};
  EXPECT_FALSE(w.observe(a, kNone));
  EXPECT_FALSE(w.observe(b, kLeft));
  EXPECT_FALSE(w.observe(c, kRight));  // back: (a, c)
  EXPECT_EQ(w.pairs_seen(), 1u);
  EXPECT_FALSE(w.observe(b, kLeft));  // right then left: the view before c (b) and this one pair
  EXPECT_EQ(w.pairs_seen(), 2u);
  EXPECT_FALSE(w.observe(a, kLeft));  // left then left: no pair
  EXPECT_FALSE(w.observe(c, kNone));  // a move: no pair
  EXPECT_EQ(w.pairs_seen(), 2u);
  EXPECT_FALSE(w.observe(a, kRight));
  EXPECT_TRUE(w.observe(c, kLeft));   // right then left: the third pair completes the count
  EXPECT_EQ(w.pairs_seen(), 3u);
  EXPECT_FALSE(w.observe(a, kRight));  // full: nothing more is kept
  EXPECT_EQ(w.pairs_seen(), 3u);
}

// Views of one place vary 10x more along x than along y. After the map a
// difference along x counts for less than the same difference along y, and
// the mean variance (the scale of distances) is about what it was.
TEST(Whitener, ADirectionInWhichViewsOfOnePlaceVaryCountsForLess) {
  const std::uint32_t pairs = 400;
  Whitener w(2, WhitenConfig{pairs, 0.01, 0.0});
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.0f, 1.0f);
  bool done = false;
  int turn = kLeft;
  for (std::uint32_t k = 0; k < 3 * pairs + 2 && !done; ++k) {
    const float x[2] = {10.0f * n(rng), n(rng)};
    done = w.observe(x, turn);
    turn = -turn;  // left, right, left, ...: every view pairs with the one before the last
  }
  ASSERT_TRUE(done);
  EXPECT_FALSE(w.active());
  ASSERT_TRUE(w.estimate());
  ASSERT_TRUE(w.active());
  const float dx[2] = {1, 0}, dy[2] = {0, 1};
  float mx[2], my[2];
  w.apply(dx, mx);
  w.apply(dy, my);
  const float lx = std::hypot(mx[0], mx[1]), ly = std::hypot(my[0], my[1]);
  EXPECT_GT(ly / lx, 7.0f) << lx << " " << ly;  // about 10x (the pairs' scatter, regularised)
  EXPECT_LT(ly / lx, 11.0f) << lx << " " << ly;
  // sqrt of the mean variance of the differences, sqrt((200 + 2) / 2) ~ 10, is kept as the scale.
  EXPECT_NEAR(std::hypot(lx, ly) / std::sqrt(2.0f), 10.0f / std::sqrt(2.0f) * std::sqrt(0.5f * (1.0f / 100 + 1.0f)), 2.0f);
}

// The trimmed pairs: one view in twenty is a slip that ended elsewhere (far
// off along y), and it spoils the two pairs it is in (a tenth of them);
// with trim 0.2 they are left out and y keeps its weight.
TEST(Whitener, TheFarthestPairsAreLeftOutAsSlips) {
  const std::uint32_t pairs = 500;
  auto weight_of_y = [&](double trim) {
    Whitener w(2, WhitenConfig{pairs, 0.01, trim});
    std::mt19937 rng(5);
    std::normal_distribution<float> n(0.0f, 1.0f);
    int turn = kLeft;
    for (std::uint32_t k = 0; k < 3 * pairs + 2; ++k) {
      const bool slip = k % 20 == 19;
      const float x[2] = {n(rng), slip ? 40.0f * n(rng) : 0.1f * n(rng)};
      if (w.observe(x, turn)) break;
      turn = -turn;
    }
    EXPECT_TRUE(w.estimate());
    const float dy[2] = {0, 1};
    float m[2];
    w.apply(dy, m);
    return std::hypot(m[0], m[1]);
  };
  EXPECT_GT(weight_of_y(0.2), 3.0f * weight_of_y(0.0));
}

TEST(Whitener, OffIdentityAndErrors) {
  Whitener off(3, WhitenConfig{});
  const float x[3] = {1, 2, 3};
  float y[3];
  EXPECT_FALSE(off.observe(x, kLeft));
  off.apply(x, y);
  EXPECT_EQ(y[0], 1.0f);
  EXPECT_EQ(y[2], 3.0f);
  auto st = off.estimate();
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("at least 2 spin-away-and-back pairs, 0 seen"), std::string::npos) << st.error().message;
  // Every pair identical: no variation to whiten by.
  Whitener flat(3, WhitenConfig{4, 0.1, 0.0});
  for (int k = 0; k < 8; ++k) (void)flat.observe(x, k % 2 ? kLeft : kRight);
  st = flat.estimate();
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("no variation"), std::string::npos) << st.error().message;
  EXPECT_FALSE(flat.active());
  EXPECT_FALSE(off.set_matrix(Eigen::MatrixXf::Identity(2, 2)));
  Eigen::MatrixXf bad = Eigen::MatrixXf::Identity(3, 3);
  bad(1, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(off.set_matrix(bad));
}

// observe() and apply() run in the clustering's cycle: no allocation.
TEST(Whitener, ObserveAndApplyAllocateNothing) {
  Whitener w(99, WhitenConfig{64, 0.1, 0.2});
  std::vector<float> x(99, 0.5f), y(99);
  std::mt19937 rng(1);
  std::normal_distribution<float> n(0.0f, 1.0f);
  int turn = kLeft;
  bool done = false;
  std::vector<std::vector<float>> inputs(300, std::vector<float>(99));
  for (auto& in : inputs)
    for (float& v : in) v = n(rng);
  const long before = engram::test::allocations();
  for (std::size_t k = 0; k < inputs.size() && !done; ++k) {
    done = w.observe(inputs[k].data(), turn);
    turn = -turn;
  }
  EXPECT_EQ(engram::test::allocations(), before);
  ASSERT_TRUE(done);
  ASSERT_TRUE(w.estimate());
  x = inputs[0];
  const long before_apply = engram::test::allocations();
  w.apply(x.data(), y.data());
  w.apply_in_place(x.data());
  EXPECT_EQ(engram::test::allocations(), before_apply);
  for (int i = 0; i < 99; ++i) EXPECT_FLOAT_EQ(x[static_cast<std::size_t>(i)], y[static_cast<std::size_t>(i)]);
}

// The memory follows the map: after transform_prototypes(W) a mapped view
// finds the node its unmapped view found (a rotation keeps every distance).
TEST(Whitener, TransformedPrototypesMatchMappedViews) {
  Bsoc m(4, 16, BsocMerge::Ward);
  std::mt19937 rng(2);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::vector<std::vector<float>> views;
  for (int k = 0; k < 40; ++k) {
    std::vector<float> v(4);
    for (float& x : v) x = n(rng);
    views.push_back(v);
    (void)m.learn(v.data());
  }
  std::vector<std::uint32_t> before;
  for (const auto& v : views) before.push_back(m.classify(v.data()).node);
  Eigen::MatrixXf rot = Eigen::MatrixXf::Identity(4, 4);
  rot(0, 0) = rot(1, 1) = 0.6f;
  rot(0, 1) = -0.8f;
  rot(1, 0) = 0.8f;
  m.transform_prototypes(rot);
  for (std::size_t k = 0; k < views.size(); ++k) {
    const Eigen::VectorXf y = rot * Eigen::Map<const Eigen::VectorXf>(views[k].data(), 4);
    EXPECT_EQ(m.classify(y.data()).node, before[k]) << "view " << k;
  }
}
