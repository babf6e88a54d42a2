#include "engram/runtime/spsc_queue.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

using engram::rt::SpscQueue;

namespace {
struct Counted {
  static inline int alive = 0;
  int v;
  explicit Counted(int x) : v(x) { ++alive; }
  Counted(const Counted& o) : v(o.v) { ++alive; }
  ~Counted() { --alive; }
};
}  // namespace

TEST(SpscQueue, EmptyAndFull) {
  SpscQueue<int> q(3);
  EXPECT_EQ(q.capacity(), 3u);
  EXPECT_EQ(q.front(), nullptr);
  EXPECT_TRUE(q.try_push(1));
  EXPECT_TRUE(q.try_push(2));
  EXPECT_TRUE(q.try_push(3));
  EXPECT_FALSE(q.try_push(4));
  EXPECT_EQ(q.size(), 3u);
  ASSERT_NE(q.front(), nullptr);
  EXPECT_EQ(*q.front(), 1);
  q.pop();
  EXPECT_TRUE(q.try_push(4));
  EXPECT_FALSE(q.try_push(5));
}

TEST(SpscQueue, WrapsAroundInOrder) {
  SpscQueue<int> q(4);
  int next_in = 0, next_out = 0;
  for (int round = 0; round < 100; ++round) {
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(q.try_push(next_in++));
    for (int k = 0; k < 3; ++k) {
      ASSERT_NE(q.front(), nullptr);
      EXPECT_EQ(*q.front(), next_out++);
      q.pop();
    }
  }
  EXPECT_EQ(q.front(), nullptr);
}

TEST(SpscQueue, ElementLifetimes) {
  Counted::alive = 0;
  {
    SpscQueue<Counted> q(4);
    EXPECT_EQ(Counted::alive, 0);  // no element constructed up front
    ASSERT_TRUE(q.try_emplace(1));
    ASSERT_TRUE(q.try_emplace(2));
    EXPECT_EQ(Counted::alive, 2);
    q.pop();
    EXPECT_EQ(Counted::alive, 1);
    ASSERT_TRUE(q.try_emplace(3));
    EXPECT_EQ(Counted::alive, 2);
  }
  EXPECT_EQ(Counted::alive, 0);  // destructor destroys what is left
}

TEST(SpscQueue, RejectsZeroCapacity) { EXPECT_THROW(SpscQueue<int>(0), std::invalid_argument); }

TEST(SpscQueue, TwoThreadsTenMillionSum) {
  constexpr std::uint64_t kN = 10'000'000;
  SpscQueue<std::uint64_t> q(1024);
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= kN; ++i) {
      while (!q.try_push(i)) std::this_thread::yield();
    }
  });
  std::uint64_t sum = 0, count = 0, last = 0;
  bool ordered = true;
  while (count < kN) {
    if (auto* v = q.front()) {
      ordered = ordered && *v == last + 1;
      last = *v;
      sum += *v;
      ++count;
      q.pop();
    }
  }
  producer.join();
  EXPECT_TRUE(ordered);
  EXPECT_EQ(sum, kN * (kN + 1) / 2);
  EXPECT_EQ(q.front(), nullptr);
}
