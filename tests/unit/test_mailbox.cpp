#include "engram/runtime/mailbox.hpp"
#include "engram/runtime/slot_queue.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

using engram::rt::Mailbox;
using engram::rt::ReadStatus;
using engram::rt::SlotQueue;

namespace {
// A payload large enough that a torn copy would be visible: every word is
// derived from the sequence number, and the last is a checksum of the rest.
struct Payload {
  std::uint64_t seq = 0;
  std::array<std::uint64_t, 62> words{};
  std::uint64_t checksum = 0;
  void fill(std::uint64_t s) {
    seq = s;
    std::uint64_t c = s;
    for (std::size_t i = 0; i < words.size(); ++i) {
      words[i] = s * 2654435761u + i;
      c ^= words[i] * (i + 1);
    }
    checksum = c;
  }
  bool intact() const {
    std::uint64_t c = seq;
    for (std::size_t i = 0; i < words.size(); ++i) {
      if (words[i] != seq * 2654435761u + i) return false;
      c ^= words[i] * (i + 1);
    }
    return c == checksum;
  }
};
}  // namespace

TEST(Mailbox, NoDataThenNewThenOld) {
  Mailbox<int> m;
  EXPECT_EQ(m.read(), ReadStatus::NoData);
  m.write(7);
  EXPECT_EQ(m.read(), ReadStatus::NewData);
  EXPECT_EQ(m.value(), 7);
  EXPECT_EQ(m.read(), ReadStatus::OldData);
  EXPECT_EQ(m.value(), 7);
  m.write(8);
  m.write(9);
  EXPECT_EQ(m.read(), ReadStatus::NewData);
  EXPECT_EQ(m.value(), 9);  // latest value wins
  EXPECT_EQ(m.writes(), 3u);
}

TEST(Mailbox, WriterAndReaderThreadsNeverTornNeverBackwards) {
  Mailbox<Payload> m;
  constexpr std::uint64_t kWrites = 2'000'000;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t s = 1; s <= kWrites; ++s) {
      m.back().fill(s);
      m.publish();
    }
    done.store(true);
  });
  std::uint64_t last = 0, reads_new = 0, torn = 0, backwards = 0;
  for (;;) {
    const bool finished = done.load();
    const ReadStatus st = m.read();
    if (st == ReadStatus::NewData) {
      ++reads_new;
      const Payload& p = m.value();
      if (!p.intact()) ++torn;
      if (p.seq <= last) ++backwards;
      last = p.seq;
    }
    if (finished && st != ReadStatus::NewData) break;
  }
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_GT(reads_new, 0u);
  EXPECT_EQ(last, kWrites);  // the final value is always seen
}

TEST(SlotQueue, FillsInPlaceAndReusesCapacity) {
  SlotQueue<std::vector<int>> q(2, [](std::vector<int>& v) { v.reserve(1000); });
  auto* s = q.acquire();
  ASSERT_NE(s, nullptr);
  const int* storage = s->data();
  s->assign(500, 1);
  EXPECT_EQ(s->data(), storage);  // no reallocation: capacity was reserved
  q.commit();
  const int* storage2 = q.acquire()->data();
  ASSERT_TRUE(q.try_push(std::vector<int>(3, 2)));  // copy-assignment keeps the reserved storage
  EXPECT_EQ(q.acquire(), nullptr);  // full
  ASSERT_NE(q.front(), nullptr);
  EXPECT_EQ(q.front()->size(), 500u);
  q.pop();
  EXPECT_EQ(q.front()->size(), 3u);
  EXPECT_EQ(q.front()->data(), storage2);
  q.pop();
  EXPECT_EQ(q.front(), nullptr);
}

TEST(SlotQueue, TwoThreadsInOrder) {
  SlotQueue<Payload> q(8);
  constexpr std::uint64_t kN = 500'000;
  std::thread producer([&] {
    for (std::uint64_t s = 1; s <= kN; ++s) {
      Payload* p;
      while (!(p = q.acquire())) std::this_thread::yield();
      p->fill(s);
      q.commit();
    }
  });
  std::uint64_t expect = 1, bad = 0;
  while (expect <= kN) {
    if (Payload* p = q.front()) {
      if (p->seq != expect || !p->intact()) ++bad;
      ++expect;
      q.pop();
    }
  }
  producer.join();
  EXPECT_EQ(bad, 0u);
}
