#include "engram/clustering/bsoc.hpp"

#include <gtest/gtest.h>

#include <array>
#include <random>
#include <tuple>
#include <vector>

#include "engram/planner/markov_chain.hpp"

using namespace engram::clustering;

namespace {
struct Recorder : MergeListener {
  std::vector<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>> merges;
  void on_merge(std::uint32_t k, std::uint32_t r, std::uint32_t m) noexcept override { merges.emplace_back(k, r, m); }
};
std::vector<float> protos(const Bsoc& b) {
  std::vector<float> v;
  for (std::uint32_t i = 0; i < b.node_count(); ++i) v.push_back(*b.prototype(i));
  return v;
}
std::vector<std::uint64_t> counts(const Bsoc& b) {
  std::vector<std::uint64_t> v;
  for (std::uint32_t i = 0; i < b.node_count(); ++i) v.push_back(b.count(i));
  return v;
}
}  // namespace

// M = 3, 1-D inputs; each step's edge weights max(n_a, n_b) * |a - b| worked by hand.
TEST(Bsoc, HandComputedMergesM3) {
  Bsoc b(1, 3);
  Recorder rec;
  b.add_merge_listener(&rec);
  const float in[] = {0, 10, 11, 30, 29, 5};
  EXPECT_EQ(b.learn(&in[0]).node, 0u);
  EXPECT_EQ(b.learn(&in[1]).node, 1u);
  EXPECT_EQ(b.learn(&in[2]).node, 2u);
  EXPECT_TRUE(rec.merges.empty());
  // 30 arrives as node 3. Edges: (0,1)=10 (0,2)=11 (0,3)=30 (1,2)=1 (1,3)=20 (2,3)=19.
  // Lightest (1,2): node 1 = (10+11)/2 = 10.5 with n = 2; node 3 (30) takes id 2.
  EXPECT_EQ(b.learn(&in[3]).node, 2u);
  EXPECT_EQ(protos(b), (std::vector<float>{0, 10.5f, 30}));
  EXPECT_EQ(counts(b), (std::vector<std::uint64_t>{1, 2, 1}));
  ASSERT_EQ(rec.merges.size(), 1u);
  EXPECT_EQ(rec.merges[0], std::make_tuple(1u, 2u, 3u));
  // 29 as node 3. Edges: (0,1)=2*10.5=21 (0,2)=30 (0,3)=29 (1,2)=2*19.5=39 (1,3)=2*18.5=37 (2,3)=1.
  // Lightest (2,3): node 2 = 29.5, n = 2. The new input merged into an existing node: no id changed.
  const Match m4 = b.learn(&in[4]);
  EXPECT_EQ(m4.node, 2u);
  EXPECT_FLOAT_EQ(m4.distance, 0.5f);
  EXPECT_EQ(protos(b), (std::vector<float>{0, 10.5f, 29.5f}));
  EXPECT_EQ(counts(b), (std::vector<std::uint64_t>{1, 2, 2}));
  EXPECT_EQ(rec.merges.size(), 1u);
  // 5 as node 3. Edges: (0,1)=21 (0,2)=59 (0,3)=5 (1,2)=38 (1,3)=2*5.5=11 (2,3)=2*24.5=49.
  // Lightest (0,3): node 0 = 2.5, n = 2.
  EXPECT_EQ(b.learn(&in[5]).node, 0u);
  EXPECT_EQ(protos(b), (std::vector<float>{2.5f, 10.5f, 29.5f}));
  EXPECT_EQ(counts(b), (std::vector<std::uint64_t>{2, 2, 2}));
  EXPECT_EQ(b.merges(), 3u);
  EXPECT_EQ(b.node_count(), 3u);
}

TEST(Bsoc, MergeReachesTheChainWhichSumsCounts) {
  Bsoc b(1, 3);
  engram::planner::MarkovChain chain({3, 2, 8});
  b.add_merge_listener(&chain);
  const float in[] = {0, 10, 11};
  for (float v : in) (void)b.learn(&v);
  // Transitions seen so far among nodes 0, 1, 2.
  chain.record(0, 0, 1);
  chain.record(0, 0, 2);
  chain.record(0, 0, 2);
  chain.record(1, 1, 2);  // becomes a self-loop of 1
  chain.record(2, 0, 0);
  chain.record(1, 0, 0);
  const float x = 30;  // merges 1 and 2 (see the hand-computed test); 30 takes id 2
  (void)b.learn(&x);
  EXPECT_EQ(chain.count(0, 0, 1), 3u);  // 1 + 2 summed into the kept node
  EXPECT_EQ(chain.total(0, 0), 3u);
  EXPECT_EQ(chain.count(1, 0, 0), 2u);  // rows summed
  EXPECT_EQ(chain.count(1, 1, 1), 1u);  // 1 -> 2 is now a self-loop of 1
  EXPECT_EQ(chain.total(2, 0), 0u);     // id 2 is the fresh node: no history
  EXPECT_EQ(chain.total(2, 1), 0u);
  EXPECT_EQ(chain.count(0, 0, 2), 0u);
}

TEST(Bsoc, CompactIdsAndMovedNodeHistoryFollows) {
  // Make an old-old merge happen while the last old node has history.
  Bsoc b(1, 4);
  engram::planner::MarkovChain chain({4, 1, 8});
  b.add_merge_listener(&chain);
  for (float v : {0.0f, 100.0f, 101.0f, 300.0f}) (void)b.learn(&v);
  chain.record(3, 0, 0);  // history of node 3 (300)
  chain.record(0, 0, 3);
  const float x = 600;  // lightest edge is (1,2); the new node (id 4) takes id 2
  EXPECT_EQ(b.learn(&x).node, 2u);
  EXPECT_FLOAT_EQ(*b.prototype(3), 300.0f);  // node 3 kept its id: only the fresh node moved
  EXPECT_EQ(chain.count(3, 0, 0), 1u);
  EXPECT_EQ(chain.count(0, 0, 3), 1u);
  EXPECT_EQ(chain.total(2, 0), 0u);
}

TEST(Bsoc, MatchesBruteForceOnRandomData) {
  // The cached lightest edges must pick the same merge as a full O(M^2) scan,
  // under Ferrer's count weight and under Ward's (whose fresh input is the
  // lightest edge of most heavy nodes: the edges it displaced are restored
  // without a rescan when it joins a node).
  for (const BsocMerge rule : {BsocMerge::Count, BsocMerge::Ward}) {
  SCOPED_TRACE(rule == BsocMerge::Ward ? "ward" : "count");
  const std::uint32_t M = rule == BsocMerge::Ward ? 40 : 12;
  const int d = 3;
  Bsoc b(d, M, rule);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<std::vector<float>> ref;  // reference model
  std::vector<std::uint64_t> ref_n;
  for (int step = 0; step < (rule == BsocMerge::Ward ? 1500 : 300); ++step) {
    std::vector<float> x(d);
    for (auto& v : x) v = u(rng);
    (void)b.learn(x.data());
    ref.push_back(x);
    ref_n.push_back(1);
    if (ref.size() > M) {
      float best = 1e30f;
      std::size_t ba = 0, bb = 0;
      for (std::size_t i = 0; i < ref.size(); ++i)
        for (std::size_t j = i + 1; j < ref.size(); ++j) {
          float s = 0;
          for (int k = 0; k < d; ++k) s += (ref[i][k] - ref[j][k]) * (ref[i][k] - ref[j][k]);
          const auto ni = static_cast<float>(ref_n[i]), nj = static_cast<float>(ref_n[j]);
          const float w = rule == BsocMerge::Ward ? std::sqrt(ni * nj / (ni + nj)) * std::sqrt(s) : std::max(ni, nj) * std::sqrt(s);
          if (w < best) {
            best = w;
            ba = i;
            bb = j;
          }
        }
      const auto na = static_cast<float>(ref_n[ba]), nb = static_cast<float>(ref_n[bb]);
      for (int k = 0; k < d; ++k) ref[ba][k] = (na * ref[ba][k] + nb * ref[bb][k]) / (na + nb);
      ref_n[ba] += ref_n[bb];
      const std::size_t last = ref.size() - 1;
      if (bb != last) {
        ref[bb] = ref[last];
        ref_n[bb] = ref_n[last];
      }
      ref.pop_back();
      ref_n.pop_back();
    }
    ASSERT_EQ(b.node_count(), ref.size());
    for (std::uint32_t i = 0; i < b.node_count(); ++i) {
      ASSERT_EQ(b.count(i), ref_n[i]) << "step " << step << " node " << i;
      for (int k = 0; k < d; ++k) ASSERT_NEAR(b.prototype(i)[k], ref[i][k], 1e-5) << "step " << step;
    }
  }
  }
}

// learn() ends by naming the input's node from the distances it worked out
// before the merge, only the merged node's and the moved node's again: the
// match and the match list must be a fresh classify()'s, bit for bit, under
// every merge rule, with the input merged into a node or kept, and with
// exact duplicates (the lowest id wins a tie).
TEST(Bsoc, LearnNamesTheSameNodeAsAFreshClassify) {
  for (const BsocMerge rule : {BsocMerge::Count, BsocMerge::Distance, BsocMerge::Ward}) {
    for (const bool keep_norm : {false, true}) {
      SCOPED_TRACE(::testing::Message() << "rule " << static_cast<int>(rule) << " keep_norm " << keep_norm);
      const int d = 5;
      Bsoc b(d, 24, rule, keep_norm);
      std::mt19937 rng(11);
      std::uniform_real_distribution<float> u(0, 1);
      std::vector<std::vector<float>> seen;
      int kept_input = 0, merged_input = 0;
      for (int step = 0; step < 800; ++step) {
        std::vector<float> x(d);
        if (!seen.empty() && step % 5 == 0) {
          x = seen[static_cast<std::size_t>(rng() % seen.size())];  // an exact repeat
        } else {
          for (auto& v : x) v = u(rng);
        }
        seen.push_back(x);
        const std::uint64_t merges_before = b.merges();
        const Match learned = b.learn(x.data());
        std::array<Match, 8> after_learn{};
        const std::size_t n_learn = b.last_matches(after_learn);
        const Match fresh = b.classify(x.data());
        std::array<Match, 8> after_classify{};
        const std::size_t n_classify = b.last_matches(after_classify);
        ASSERT_EQ(learned.node, fresh.node) << "step " << step;
        ASSERT_EQ(learned.distance, fresh.distance) << "step " << step;  // bit for bit, not near
        ASSERT_EQ(n_learn, n_classify);
        for (std::size_t k = 0; k < n_learn; ++k) {
          ASSERT_EQ(after_learn[k].node, after_classify[k].node) << "step " << step << " match " << k;
          ASSERT_EQ(after_learn[k].distance, after_classify[k].distance) << "step " << step << " match " << k;
        }
        if (b.merges() > merges_before) (fresh.distance == 0.0f && b.count(fresh.node) == 1 ? kept_input : merged_input)++;
      }
      // Both ways a merge can end were exercised.
      EXPECT_GT(kept_input, 10);
      EXPECT_GT(merged_input, 10);
    }
  }
}

// Shift-tolerant matching: a view slid sideways by one column matches its
// place exactly (edge columns repeat), and learning it keeps the prototype
// sharp instead of averaging the two positions.
TEST(Bsoc, ShiftTolerantMatchingAlignsAViewSlidSideways) {
  const std::vector<float> x = {0, 0, 1, 5, 2, 0, 0, 0};
  const std::vector<float> y = {0, 0, 0, 1, 5, 2, 0, 0};  // x slid one column right
  const std::vector<float> far = {9, 9, 9, 9, 9, 9, 9, 9};
  Bsoc plain(8, 2);
  plain.learn(x.data());
  plain.learn(far.data());
  EXPECT_GT(plain.classify(y.data()).distance, 1.0f);

  Bsoc b(8, 2);
  ASSERT_TRUE(b.set_alignment(Alignment{8, 1, 1, 2}));
  b.learn(x.data());
  b.learn(far.data());
  const Match m = b.classify(y.data());
  EXPECT_EQ(m.node, 0u);
  EXPECT_FLOAT_EQ(m.distance, 0.0f);
  // Learned: y joins node 0 (distance 0 after alignment), whose prototype stays x.
  EXPECT_EQ(b.learn(y.data()).node, 0u);
  EXPECT_EQ(b.node_count(), 2u);
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_FLOAT_EQ(b.prototype(0)[i], x[i]) << i;
}

TEST(Bsoc, AlignmentRefusesAGeometryThatDoesNotFit) {
  Bsoc b(8, 2);
  EXPECT_FALSE(b.set_alignment(Alignment{4, 1, 1, 1}));   // 4 x 1 x 1 != 8 values
  EXPECT_FALSE(b.set_alignment(Alignment{8, 1, 1, 8}));   // a shift as wide as the image
  EXPECT_FALSE(b.set_alignment(Alignment{8, 1, 1, -1}));
  EXPECT_TRUE(b.set_alignment(Alignment{4, 2, 1, 1}));
  EXPECT_TRUE(b.set_alignment(Alignment{0, 0, 0, 0}));    // off
}

// Two look-alike places, 0 and 0.3, seen 50 times each, then a stray view
// at 1.2 (a pose the body rarely rests at). By plain distance the lightest
// edge is the two places (0.3 < 0.9), so they become one node and the
// stray view keeps a node of its own. Ward's weight sqrt(na nb / (na + nb)) d
// makes that edge sqrt(25) 0.3 = 1.5 and the stray's sqrt(50/51) 0.9 = 0.89:
// the stray view joins its nearest place and both places stay apart.
TEST(Bsoc, WardJoinsAStrayViewToItsPlaceBeforeTwoPlacesJoin) {
  for (const BsocMerge rule : {BsocMerge::Distance, BsocMerge::Ward}) {
    Bsoc b(1, 2, rule);
    for (int k = 0; k < 50; ++k) {
      const float a = 0.0f, c = 0.3f;
      (void)b.learn(&a);
      (void)b.learn(&c);
    }
    ASSERT_EQ(counts(b), (std::vector<std::uint64_t>{50, 50}));
    const float stray = 1.2f;
    (void)b.learn(&stray);
    const auto p = protos(b);
    ASSERT_EQ(p.size(), 2u);
    if (rule == BsocMerge::Distance) {
      EXPECT_NEAR(p[0], 0.15f, 1e-5f);  // the two places, merged
      EXPECT_EQ(counts(b), (std::vector<std::uint64_t>{100, 1}));
      EXPECT_FLOAT_EQ(p[1], 1.2f);
    } else {
      EXPECT_FLOAT_EQ(p[0], 0.0f);
      EXPECT_NEAR(p[1], (50 * 0.3f + 1.2f) / 51, 1e-5f);
      EXPECT_EQ(counts(b), (std::vector<std::uint64_t>{50, 51}));
    }
  }
}
