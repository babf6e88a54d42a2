#include "engram/planner/markov_chain.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <atomic>
#include <cmath>

namespace engram::planner {
namespace {
std::atomic<std::uint64_t> g_structure{0};  // lock-free on every platform we build for
}

void MarkovChain::restructure() noexcept { structure_ = g_structure.fetch_add(1, std::memory_order_relaxed) + 1; }

MarkovChain::MarkovChain(const ChainConfig& cfg)
    : cfg_(cfg),
      slots_(static_cast<std::size_t>(cfg.nodes) * cfg.actions * cfg.max_successors, Successor{0, 0, 0}),
      used_(static_cast<std::size_t>(cfg.nodes) * cfg.actions, 0),
      total_(static_cast<std::size_t>(cfg.nodes) * cfg.actions, 0) {
  restructure();
}

void MarkovChain::recost(std::size_t r) noexcept {
  Successor* s = &slots_[r * cfg_.max_successors];
  const double total = static_cast<double>(total_[r]);
  for (std::uint32_t k = 0; k < used_[r]; ++k) {
    s[k].cost = static_cast<float>(-std::log(static_cast<double>(s[k].count) / total));
  }
}

void MarkovChain::log_change(std::uint32_t slot, std::uint32_t old_node, std::uint32_t new_node) noexcept {
  const std::uint64_t before = structure_;
  restructure();
  log_[log_count_ % kChangeLog] = EdgeChange{before, structure_, slot, old_node, new_node};
  ++log_count_;
}

void MarkovChain::add(std::size_t r, std::uint32_t to, std::uint32_t n, bool log) noexcept {
  Successor* s = &slots_[r * cfg_.max_successors];
  for (std::uint32_t k = 0; k < used_[r]; ++k) {
    if (s[k].node == to) {
      s[k].count += n;
      total_[r] += n;
      return;
    }
  }
  const auto base = static_cast<std::uint32_t>(r * cfg_.max_successors);
  if (used_[r] < cfg_.max_successors) {
    if (log) log_change(base + used_[r], clustering::kNoNode, to);
    s[used_[r]++] = Successor{to, n, 0};
    total_[r] += n;
    return;
  }
  // Full: forget the least-counted successor (bounded memory).
  std::uint32_t victim = 0;
  for (std::uint32_t k = 1; k < used_[r]; ++k)
    if (s[k].count < s[victim].count) victim = k;
  if (log) log_change(base + victim, s[victim].node, to);
  total_[r] -= s[victim].count;
  s[victim] = Successor{to, n, 0};
  total_[r] += n;
}

void MarkovChain::clear() noexcept {
  std::fill(used_.begin(), used_.end(), std::uint8_t{0});
  std::fill(total_.begin(), total_.end(), std::uint64_t{0});
  transitions_ = 0;
  restructure();
}

bool MarkovChain::record(std::uint32_t from, std::uint32_t action, std::uint32_t to) noexcept {
  if (from >= cfg_.nodes || to >= cfg_.nodes || action >= cfg_.actions) return false;
  const std::size_t r = row(from, action);
  add(r, to, 1, true);
  recost(r);
  ++transitions_;
  return true;
}

bool MarkovChain::set_row(std::uint32_t from, std::uint32_t action, std::span<const Successor> successors) noexcept {
  if (from >= cfg_.nodes || action >= cfg_.actions) return false;
  const std::size_t r = row(from, action);
  clear_row(r);
  for (const Successor& s : successors) {
    if (used_[r] == cfg_.max_successors) break;
    if (s.node < cfg_.nodes && s.count > 0) add(r, s.node, s.count, false);
  }
  recost(r);
  restructure();
  ++transitions_;
  return true;
}

std::uint32_t MarkovChain::count(std::uint32_t from, std::uint32_t action, std::uint32_t to) const noexcept {
  if (from >= cfg_.nodes || action >= cfg_.actions) return 0;
  for (const auto& s : successors(from, action))
    if (s.node == to) return s.count;
  return 0;
}

double MarkovChain::probability(std::uint32_t from, std::uint32_t action, std::uint32_t to) const noexcept {
  if (from >= cfg_.nodes || action >= cfg_.actions) return 0;
  const std::uint64_t t = total(from, action);
  return t == 0 ? 0.0 : static_cast<double>(count(from, action, to)) / static_cast<double>(t);
}

void MarkovChain::merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept {
  if (kept >= cfg_.nodes || removed >= cfg_.nodes || kept == removed) return;
  restructure();
  const std::uint32_t K = cfg_.max_successors;
  // 1. Every transition into `removed` now goes into `kept` (columns summed).
  for (std::uint32_t i = 0; i < cfg_.nodes; ++i) {
    if (i == removed) continue;
    for (std::uint32_t a = 0; a < cfg_.actions; ++a) {
      const std::size_t r = row(i, a);
      Successor* s = &slots_[r * K];
      std::uint32_t into_removed = 0;
      for (std::uint32_t k = 0; k < used_[r]; ++k) {
        if (s[k].node == removed) {
          into_removed = s[k].count;
          total_[r] -= s[k].count;
          s[k] = s[--used_[r]];
          break;
        }
      }
      if (into_removed) {
        add(r, kept, into_removed, false);
        recost(r);
      }
    }
  }
  // 2. removed's own row is summed into kept's (a self-loop of removed becomes one of kept).
  for (std::uint32_t a = 0; a < cfg_.actions; ++a) {
    const std::size_t rr = row(removed, a), rk = row(kept, a);
    const Successor* s = &slots_[rr * K];
    for (std::uint32_t k = 0; k < used_[rr]; ++k) add(rk, s[k].node == removed ? kept : s[k].node, s[k].count, false);
    clear_row(rr);
    recost(rk);
  }
  // 3. The node `moved` takes the id `removed`.
  if (moved != removed && moved < cfg_.nodes) {
    for (std::uint32_t a = 0; a < cfg_.actions; ++a) {
      const std::size_t from = row(moved, a), to = row(removed, a);
      std::copy_n(&slots_[from * K], used_[from], &slots_[to * K]);
      used_[to] = used_[from];
      total_[to] = total_[from];
      clear_row(from);
    }
    for (std::size_t r = 0; r < used_.size(); ++r) {
      Successor* s = &slots_[r * K];
      for (std::uint32_t k = 0; k < used_[r]; ++k)
        if (s[k].node == moved) s[k].node = removed;
    }
  }
}

namespace {
// After the chain's arrays, optionally: the memory identity it follows.
constexpr std::uint32_t kIdentityTag = 0x31444d45;  // "EMD1"
}  // namespace

std::vector<char> MarkovChain::serialize(const MemoryIdentity* followed) const {
  persist::BlobWriter w;
  w.put<std::uint32_t>(cfg_.nodes);
  w.put<std::uint32_t>(cfg_.actions);
  w.put<std::uint32_t>(cfg_.max_successors);
  w.put<std::uint64_t>(transitions_);
  w.put_array(used_.data(), used_.size());
  w.put_array(total_.data(), total_.size());
  // Only node and count are stored; costs are derived.
  std::vector<std::uint32_t> flat;
  flat.reserve(slots_.size() * 2);
  for (const auto& s : slots_) {
    flat.push_back(s.node);
    flat.push_back(s.count);
  }
  w.put_array(flat.data(), flat.size());
  if (followed && followed->known) {
    w.put<std::uint32_t>(kIdentityTag);
    w.put<std::uint64_t>(followed->instance);
    w.put<std::uint64_t>(followed->merge_seq);
    w.put<std::uint64_t>(followed->version);
  }
  return w.bytes();
}

Status MarkovChain::deserialize(const std::vector<char>& payload, const std::string& what, MemoryIdentity* followed) {
  persist::BlobReader r(payload.data(), payload.size(), what);
  std::uint32_t nodes = 0, actions = 0, k = 0;
  std::uint64_t transitions = 0;
  for (Status st : {r.get(nodes), r.get(actions), r.get(k), r.get(transitions)})
    if (!st) return st;
  if (nodes != cfg_.nodes) return make_error(fmt::format("{}: chain over {} nodes, {} configured", what, nodes, cfg_.nodes));
  if (actions != cfg_.actions) {
    return make_error(fmt::format("{}: chain over {} actions, {} configured", what, actions, cfg_.actions));
  }
  if (k != cfg_.max_successors) {
    return make_error(fmt::format("{}: chain keeps {} successors per row, {} configured", what, k, cfg_.max_successors));
  }
  std::vector<std::uint8_t> used;
  std::vector<std::uint64_t> total;
  std::vector<std::uint32_t> flat;
  if (auto st = r.get_array(used, used_.size()); !st) return st;
  if (auto st = r.get_array(total, total_.size()); !st) return st;
  if (auto st = r.get_array(flat, slots_.size() * 2); !st) return st;
  if (used.size() != used_.size() || total.size() != total_.size() || flat.size() != slots_.size() * 2) {
    return make_error(fmt::format("{}: chain arrays have the wrong size", what));
  }
  MemoryIdentity id;
  if (!r.at_end()) {  // a file of an older engram ends here
    std::uint32_t tag = 0;
    for (Status st : {r.get(tag), r.get(id.instance), r.get(id.merge_seq), r.get(id.version)})
      if (!st) return st;
    if (tag != kIdentityTag || !r.at_end()) return make_error(fmt::format("{}: unknown data after the chain", what));
    id.known = true;
  }
  for (std::size_t row_i = 0; row_i < used.size(); ++row_i) {
    if (used[row_i] > k) return make_error(fmt::format("{}: a row claims {} successors of {}", what, used[row_i], k));
    std::uint64_t sum = 0;
    for (std::uint32_t j = 0; j < used[row_i]; ++j) {
      const std::uint32_t node = flat[(row_i * k + j) * 2];
      if (node >= nodes) return make_error(fmt::format("{}: a transition leads to node {} of {}", what, node, nodes));
      sum += flat[(row_i * k + j) * 2 + 1];
    }
    if (sum != total[row_i]) return make_error(fmt::format("{}: a row's counts do not add up to its total", what));
  }
  used_ = std::move(used);
  total_ = std::move(total);
  for (std::size_t i = 0; i < slots_.size(); ++i) slots_[i] = Successor{flat[i * 2], flat[i * 2 + 1], 0};
  for (std::size_t row_i = 0; row_i < used_.size(); ++row_i) recost(row_i);
  transitions_ = transitions;
  restructure();
  if (followed) *followed = id;
  return {};
}

std::uint32_t follow_merge(std::uint32_t* ids, std::uint32_t count, std::uint32_t kept, std::uint32_t removed,
                           std::uint32_t moved) noexcept {
  std::uint32_t w = 0;
  for (std::uint32_t k = 0; k < count; ++k) {
    const std::uint32_t id = merged_id(ids[k], kept, removed, moved);
    bool dup = false;
    for (std::uint32_t j = 0; j < w; ++j) dup |= ids[j] == id;
    if (!dup) ids[w++] = id;
  }
  return w;
}

Status save_chain(const std::string& path, const MarkovChain& c, const MemoryIdentity* followed) {
  return persist::save_atomic(path, "markov-chain", c.serialize(followed));
}

Status load_chain(const std::string& path, MarkovChain& c, MemoryIdentity* followed) {
  auto payload = persist::load_blob(path, "markov-chain");
  if (!payload) return payload.error();
  return c.deserialize(*payload, "memory file " + path, followed);
}

}  // namespace engram::planner
