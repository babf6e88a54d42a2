#pragma once
// Building a clusterer from configuration, saving and loading it, and the
// quality metrics. Not real-time safe.
#include <memory>
#include <string>
#include <vector>

#include <map>
#include <span>

#include "engram/clustering/bsoc.hpp"
#include "engram/clustering/clusterer_registry.hpp"
#include "engram/clustering/features.hpp"
#include "engram/clustering/kohonen_som.hpp"
#include "engram/clustering/touzet_som.hpp"
#include "engram/clustering/whitener.hpp"
#include "engram/runtime/config.hpp"

namespace engram::clustering {

struct ClustererConfig {
  ClustererKind kind = ClustererKind::Bsoc;
  std::uint32_t nodes = 512;
  int grid_width = 0;  // 0 = derived from nodes (as square as possible)
  float alpha_winner = 0.9f;
  float alpha_neighbour = 0.4f;
  float kohonen_alpha_initial = 0.5f;
  float kohonen_alpha_final = 0.02f;
  std::uint64_t kohonen_decay_steps = 5000;
  SomInit init = SomInit::FirstInputs;
  BsocMerge bsoc_merge = BsocMerge::Distance;
  bool bsoc_keep_norm = true;
  std::uint64_t seed = 1;
  Alignment alignment;  // geometry from features.*, shift from memory.max_shift
  /// The keys a clusterer declares itself (ClustererEntry::add_keys), key -> text.
  std::map<std::string, std::string> params;
};

/// W x H for `nodes` (W = grid_width if set, else the divisor closest to sqrt).
Grid grid_for(std::uint32_t nodes, int grid_width);

/// The clusterer cfg.kind names in `registry`. Errors (code 2) for
/// impossible combinations: grid width not dividing nodes, BSOC too large.
/// `feature_tag` (FeatureExtractor::tag()) goes into memory files.
Result<std::unique_ptr<Clusterer>> make_clusterer(const ClustererConfig& cfg, int dims, const std::string& feature_tag = "",
                                                  std::span<const ClustererEntry> registry = builtin_clusterers());
/// The built-in clusterers' factories (src/clusterers.cpp registers them).
Result<std::unique_ptr<Clusterer>> make_touzet(const ClustererConfig& cfg, int dims);
Result<std::unique_ptr<Clusterer>> make_kohonen(const ClustererConfig& cfg, int dims);
Result<std::unique_ptr<Clusterer>> make_bsoc(const ClustererConfig& cfg, int dims);
/// A SOM's grid for cfg.nodes and cfg.grid_width; an error when the width does not divide them.
Result<Grid> som_grid(const ClustererConfig& cfg);

/// Adds memory.nodes, the memory's capacity: the one declaration of the key
/// for every component whose node ids are the memory's.
void add_capacity_schema(ConfigSchema& s);
/// Adds memory.* (memory.nodes included, memory.clusterer naming the
/// registry's clusterers, and their own keys) and features.* keys to a
/// component's schema.
void add_memory_schema(ConfigSchema& s, std::span<const ClustererEntry> registry = builtin_clusterers());
/// memory.whiten_pairs and memory.whiten_lambda (add_memory_schema).
WhitenConfig whiten_config_from(const Config& c);
ClustererConfig clusterer_config_from(const Config& c, std::span<const ClustererEntry> registry = builtin_clusterers());
FeatureConfig feature_config_from(const Config& c);

/// Atomically saves the clusterer to `path` (kind "clusterer").
Status save_clusterer(const std::string& path, const Clusterer& c);
/// Loads `path` into `c`; refuses a damaged or mismatched file (wrong kind,
/// dimensions, node count) with a message, leaving `c` and the file unchanged.
Status load_clusterer(const std::string& path, Clusterer& c);

/// Mean distance from each sample to its winner.
double quantization_error(const Clusterer& c, const std::vector<float>& samples, int dims);
/// Fraction of samples whose two nearest nodes are not grid neighbours; NaN
/// for a clusterer without a map topology (BSOC).
double topographic_error(const Clusterer& c, const std::vector<float>& samples, int dims);

}  // namespace engram::clustering
