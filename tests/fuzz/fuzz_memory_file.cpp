// Memory files: the container (magic, version, size, checksum, kind) and,
// behind it, each clusterer's and the chain's payload. A file that loads
// must then work: the memory classifies and learns, the chain plans.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engram/planner/planner.hpp"
#include "engram/runtime/persist.hpp"
#include "fuzz_common.hpp"

using namespace engram;

namespace {
void exercise(clustering::Clusterer& c) {
  const float x[fuzz::kDims] = {0.1f, 0.5f, 0.9f, 0.2f, 0.4f, 0.6f};
  for (int i = 0; i < 3; ++i) (void)c.learn(x);
  (void)c.classify(x);
  clustering::Match m[4];
  (void)c.last_matches(m);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const auto sel = static_cast<fuzz::MemorySelector>(data[0] % fuzz::kSelectors);
  const std::vector<char> bytes(reinterpret_cast<const char*>(data) + 1, reinterpret_cast<const char*>(data) + size);
  switch (sel) {
    case fuzz::kFileContainer: {
      auto payload = persist::parse_blob(bytes.data(), bytes.size(), "clusterer", "fuzz.mem");
      if (!payload) return 0;
      auto c = fuzz::small_clusterer(clustering::ClustererKind::Bsoc);
      if (c->deserialize(*payload, "fuzz.mem")) exercise(*c);
      return 0;
    }
    case fuzz::kBsocPayload:
    case fuzz::kKohonenPayload:
    case fuzz::kTouzetPayload: {
      const auto kind = sel == fuzz::kBsocPayload      ? clustering::ClustererKind::Bsoc
                        : sel == fuzz::kKohonenPayload ? clustering::ClustererKind::Kohonen
                                                       : clustering::ClustererKind::Touzet;
      auto c = fuzz::small_clusterer(kind);
      if (c->deserialize(bytes, "fuzz.mem")) exercise(*c);
      return 0;
    }
    case fuzz::kChainPayload:
    default: {
      planner::MarkovChain chain(fuzz::small_chain());
      if (!chain.deserialize(bytes, "fuzz.chain")) return 0;
      planner::Planner p(fuzz::small_chain());
      (void)p.plan(chain, 0, fuzz::kNodes - 1, planner::EdgeCost::LogProbability, 0.1f);
      chain.record(0, 1, 2);
      return 0;
    }
  }
}
