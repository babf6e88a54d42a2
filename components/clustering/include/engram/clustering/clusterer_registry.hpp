#pragma once
// The clusterers a memory can be, by name (memory.clusterer). A new
// clusterer is one file (its class, derived from Clusterer, and a factory)
// and one line in src/clusterers.cpp; its file id (ClustererKind) is a
// number no other clusterer has had, since memory files record it.
// Not real-time safe.
#include <map>
#include <memory>
#include <span>
#include <string>

#include "engram/clustering/clusterer.hpp"
#include "engram/runtime/config.hpp"
#include "engram/runtime/result.hpp"

namespace engram::clustering {

struct ClustererConfig;

using ClustererFactory = Result<std::unique_ptr<Clusterer>> (*)(const ClustererConfig& cfg, int dims);

struct ClustererEntry {
  const char* name;  // memory.clusterer's value, and how messages name it
  ClustererKind id;  // recorded in memory files: never reuse one
  const char* help;
  ClustererFactory make;
  /// Keys of its own (memory.NAME_*), offered with every memory; their
  /// values reach the factory in ClustererConfig::params, as text.
  void (*add_keys)(ConfigSchema&) = nullptr;
};

/// The built-in clusterers: touzet, kohonen, bsoc.
std::span<const ClustererEntry> builtin_clusterers();
/// The entry named `name` or with id `id` in `registry`, or null.
const ClustererEntry* find_clusterer(std::span<const ClustererEntry> registry, const std::string& name);
const ClustererEntry* find_clusterer(std::span<const ClustererEntry> registry, ClustererKind id);

}  // namespace engram::clustering
