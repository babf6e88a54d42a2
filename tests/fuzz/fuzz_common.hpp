#pragma once
// Shared by the fuzz targets and fuzz_seeds: the small memory and chain
// configurations the memory-file target reads payloads into.
#include <cstdint>
#include <memory>
#include <string>

#include "engram/clustering/memory.hpp"
#include "engram/planner/markov_chain.hpp"

namespace engram::fuzz {

inline constexpr int kDims = 6;
inline constexpr std::uint32_t kNodes = 16;
inline constexpr const char* kTag = "3x2 grey raw";

inline std::unique_ptr<clustering::Clusterer> small_clusterer(clustering::ClustererKind kind) {
  clustering::ClustererConfig c;
  c.kind = kind;
  c.nodes = kNodes;
  return std::move(clustering::make_clusterer(c, kDims, kTag).value());
}
inline planner::ChainConfig small_chain() { return planner::ChainConfig{kNodes, 4, 4}; }

// The first byte of a memory-file input says what the rest is.
enum MemorySelector : std::uint8_t { kFileContainer = 0, kBsocPayload, kKohonenPayload, kTouzetPayload, kChainPayload, kSelectors };

}  // namespace engram::fuzz
