// The registry of clusterers. A new clusterer is one file with its class
// and factory, and one line here.
#include "engram/clustering/clusterer_registry.hpp"
#include "engram/clustering/memory.hpp"

namespace engram::clustering {

std::span<const ClustererEntry> builtin_clusterers() {
  static const ClustererEntry kClusterers[] = {
      {"touzet", ClustererKind::Touzet, "Touzet's SOM: fixed winner and neighbour rates", &make_touzet},
      {"kohonen", ClustererKind::Kohonen, "Kohonen's SOM: rate and radius decay over memory.kohonen_decay_steps", &make_kohonen},
      {"bsoc", ClustererKind::Bsoc, "BSOC: a bounded set of prototypes, the closest pair merged when full", &make_bsoc},
  };
  return kClusterers;
}

const ClustererEntry* find_clusterer(std::span<const ClustererEntry> registry, const std::string& name) {
  for (const auto& e : registry)
    if (name == e.name) return &e;
  return nullptr;
}

const ClustererEntry* find_clusterer(std::span<const ClustererEntry> registry, ClustererKind id) {
  for (const auto& e : registry)
    if (id == e.id) return &e;
  return nullptr;
}

}  // namespace engram::clustering
