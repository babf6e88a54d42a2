#include "engram/planner/consolidation.hpp"
#include "engram/planner/belief.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>

namespace engram::planner {

History::History(std::uint32_t capacity) : ring_(std::max<std::uint32_t>(capacity, 1)) {}

void History::push(std::uint8_t action, std::span<const clustering::Match> matches) noexcept {
  Step& s = ring_[head_];
  s.action = action;
  s.count = static_cast<std::uint8_t>(std::min(matches.size(), s.matches.size()));
  std::copy_n(matches.begin(), s.count, s.matches.begin());
  head_ = (head_ + 1) % capacity();
  size_ = std::min(size_ + 1, capacity());
}

void History::merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept {
  for (std::uint32_t i = 0; i < size_; ++i) {
    Step& s = ring_[(head_ + capacity() - size_ + i) % capacity()];
    // Renamed in place; a match that now names the same node as a nearer
    // one is dropped (the nearer distance stands for the merged node).
    std::uint8_t out = 0;
    for (std::uint8_t k = 0; k < s.count; ++k) {
      clustering::Match m = s.matches[k];
      m.node = merged_id(m.node, kept, removed, moved);
      bool dup = false;
      for (std::uint8_t j = 0; j < out; ++j) dup |= s.matches[j].node == m.node;
      if (!dup) s.matches[out++] = m;
    }
    s.count = out;
  }
}

namespace {

// A transition's key: its row (from x actions + action) above, its target below.
std::uint64_t key_of(std::size_t row, std::uint32_t to) noexcept { return (static_cast<std::uint64_t>(row) << 32) | to; }
std::size_t row_of(std::uint64_t key) noexcept { return static_cast<std::size_t>(key >> 32); }

}  // namespace

ConsolidationStats consolidate(const History& history, MarkovChain& chain, const ConsolidationConfig& cfg) {
  const auto t0 = std::chrono::steady_clock::now();
  ConsolidationStats st;
  const std::uint32_t T = history.size();
  st.steps = T;
  if (T < 2 || cfg.iterations == 0) return st;
  const std::uint32_t M = chain.nodes(), A = chain.actions();
  constexpr std::size_t K = clustering::kMaxMatches;

  // Each step's candidates and their likelihoods, as the belief weighs them.
  std::vector<std::array<double, K>> like(T);
  for (std::uint32_t t = 0; t < T; ++t) {
    const History::Step& s = history.at(t);
    const double d0 = s.count ? std::max(1e-12, static_cast<double>(s.matches[0].distance)) : 1.0;
    for (std::uint8_t k = 0; k < s.count; ++k)
      like[t][k] = match_likelihood(d0, s.matches[k].distance, cfg.sharpness);
  }
  auto linked = [&](std::uint32_t t) {  // step t follows step t-1 by a known action
    const History::Step& s = history.at(t);
    return t > 0 && s.action != History::kBreak && s.action < A && s.count > 0 && history.at(t - 1).count > 0;
  };

  // The chain's counts, less what the winners of these steps taught it.
  std::unordered_map<std::uint64_t, double> base;
  std::vector<double> base_total(static_cast<std::size_t>(M) * A, 0.0);
  for (std::uint32_t i = 0; i < M; ++i)
    for (std::uint32_t a = 0; a < A; ++a)
      for (const Successor& s : chain.successors(i, a)) {
        base[key_of(static_cast<std::size_t>(i) * A + a, s.node)] += s.count;
        base_total[static_cast<std::size_t>(i) * A + a] += s.count;
      }
  std::unordered_map<std::uint64_t, double> soft;  // expected counts from the steps
  for (std::uint32_t t = 1; t < T; ++t) {
    if (!linked(t)) continue;
    ++st.transitions;
    const std::uint32_t i = history.at(t - 1).matches[0].node, j = history.at(t).matches[0].node, a = history.at(t).action;
    if (i >= M || j >= M) continue;
    auto it = base.find(key_of(static_cast<std::size_t>(i) * A + a, j));
    if (it != base.end() && it->second >= 1) {  // (a winner's count the row has since forgotten stays out)
      it->second -= 1;
      base_total[static_cast<std::size_t>(i) * A + a] -= 1;
      soft[key_of(static_cast<std::size_t>(i) * A + a, j)] += 1;
    }
  }
  std::vector<double> soft_total(base_total.size(), 0.0);
  auto total_soft = [&] {
    std::fill(soft_total.begin(), soft_total.end(), 0.0);
    for (const auto& [key, v] : soft) soft_total[row_of(key)] += v;
  };
  total_soft();

  // P(j | i, a) from base + soft, with `unseen` for a pair never counted; a
  // row never counted at all says nothing (every candidate alike).
  auto trans = [&](std::uint32_t i, std::uint32_t a, std::uint32_t j, std::uint8_t candidates) {
    const std::size_t r = static_cast<std::size_t>(i) * A + a;
    const double n = base_total[r] + soft_total[r];
    if (!(n > 0.5)) return 1.0 / candidates;
    const std::uint64_t key = key_of(r, j);
    double c = cfg.unseen;
    if (auto b = base.find(key); b != base.end()) c += b->second;
    if (auto s = soft.find(key); s != soft.end()) c += s->second;
    return c / (n + cfg.unseen);
  };

  std::vector<std::array<double, K>> alpha(T), beta(T);
  std::vector<std::array<double, K * K>> tr(T);  // tr[t][p * K + q]: P(match q of t | match p of t-1, a_t)
  std::unordered_map<std::uint64_t, double> next_soft;
  for (std::uint32_t it = 0; it < cfg.iterations; ++it) {
    for (std::uint32_t t = 1; t < T; ++t) {
      if (!linked(t)) continue;
      const History::Step& prev = history.at(t - 1);
      const History::Step& cur = history.at(t);
      for (std::uint8_t p = 0; p < prev.count; ++p)
        for (std::uint8_t q = 0; q < cur.count; ++q)
          tr[t][p * K + q] = prev.matches[p].node < M && cur.matches[q].node < M
                                 ? trans(prev.matches[p].node, cur.action, cur.matches[q].node, cur.count)
                                 : 0.0;
    }
    // Forward, scaled to sum 1 each step.
    for (std::uint32_t t = 0; t < T; ++t) {
      const History::Step& cur = history.at(t);
      double sum = 0;
      for (std::uint8_t q = 0; q < cur.count; ++q) {
        double v = like[t][q];
        if (linked(t)) {
          double in = 0;
          for (std::uint8_t p = 0; p < history.at(t - 1).count; ++p) in += alpha[t - 1][p] * tr[t][p * K + q];
          v *= in;
        }
        alpha[t][q] = v;
        sum += v;
      }
      if (!(sum > 0)) {  // nothing in the chain explains it: the percept alone
        sum = 0;
        for (std::uint8_t q = 0; q < cur.count; ++q) sum += alpha[t][q] = like[t][q];
      }
      for (std::uint8_t q = 0; q < cur.count; ++q) alpha[t][q] /= sum > 0 ? sum : 1.0;
    }
    // Backward, scaled likewise (any per-step scale cancels in the pair probabilities).
    for (std::uint32_t t = T; t-- > 0;) {
      const History::Step& cur = history.at(t);
      const bool next_linked = t + 1 < T && linked(t + 1);
      double sum = 0;
      for (std::uint8_t p = 0; p < cur.count; ++p) {
        double v = 1.0;
        if (next_linked) {
          v = 0;
          const History::Step& nx = history.at(t + 1);
          for (std::uint8_t q = 0; q < nx.count; ++q) v += tr[t + 1][p * K + q] * like[t + 1][q] * beta[t + 1][q];
        }
        beta[t][p] = v;
        sum += v;
      }
      if (!(sum > 0))
        for (std::uint8_t p = 0; p < cur.count; ++p) beta[t][p] = 1.0;
      else
        for (std::uint8_t p = 0; p < cur.count; ++p) beta[t][p] /= sum;
    }
    // Expected pair counts.
    next_soft.clear();
    st.relabelled = 0;
    for (std::uint32_t t = 1; t < T; ++t) {
      if (!linked(t)) continue;
      const History::Step& prev = history.at(t - 1);
      const History::Step& cur = history.at(t);
      double xi[K * K];
      double sum = 0;
      for (std::uint8_t p = 0; p < prev.count; ++p)
        for (std::uint8_t q = 0; q < cur.count; ++q)
          sum += xi[p * K + q] = alpha[t - 1][p] * tr[t][p * K + q] * like[t][q] * beta[t][q];
      if (!(sum > 0)) continue;
      for (std::uint8_t p = 0; p < prev.count; ++p)
        for (std::uint8_t q = 0; q < cur.count; ++q) {
          const double w = xi[p * K + q] / sum;
          if (w < 1e-4 || prev.matches[p].node >= M || cur.matches[q].node >= M) continue;
          next_soft[key_of(static_cast<std::size_t>(prev.matches[p].node) * A + cur.action, cur.matches[q].node)] += w;
          if (p != 0 || q != 0) st.relabelled += w;
        }
    }
    soft.swap(next_soft);
    total_soft();
  }

  // Written back in whole counts, row by row, most counted first.
  for (const auto& [key, v] : soft) base[key] += v;
  std::unordered_map<std::size_t, std::vector<std::pair<std::uint32_t, double>>> rows;
  for (const auto& [key, v] : base) rows[row_of(key)].emplace_back(static_cast<std::uint32_t>(key & 0xFFFFFFFFu), v);
  std::vector<Successor> out;
  for (auto& [r, row] : rows) {
    std::sort(row.begin(), row.end(), [](const auto& x, const auto& y) { return x.second > y.second; });
    out.clear();
    for (const auto& [to, v] : row) {
      auto n = static_cast<std::uint32_t>(std::lround(v));
      // A row seen only in doubt (every share under one half) keeps its likeliest outcome.
      if (out.empty() && n == 0 && v > 0.25) n = 1;
      if (n == 0) break;
      out.push_back(Successor{to, n, 0.0f});
    }
    chain.set_row(static_cast<std::uint32_t>(r / A), static_cast<std::uint32_t>(r % A), out);
  }
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

}  // namespace engram::planner
