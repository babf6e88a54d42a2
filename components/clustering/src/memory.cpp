#include "engram/clustering/memory.hpp"

#include <fmt/core.h>

#include <cmath>
#include <limits>

namespace engram::clustering {

Grid grid_for(std::uint32_t nodes, int grid_width) {
  Grid g;
  if (grid_width > 0) {
    g.width = grid_width;
  } else {
    int w = static_cast<int>(std::sqrt(static_cast<double>(nodes)));
    while (w > 1 && nodes % static_cast<std::uint32_t>(w) != 0) --w;
    g.width = std::max(1, w);
    // Prefer the wider side horizontally.
    g.width = static_cast<int>(nodes) / g.width >= g.width ? static_cast<int>(nodes) / g.width : g.width;
  }
  g.height = static_cast<int>(nodes) / g.width;
  return g;
}

Result<std::unique_ptr<Clusterer>> make_touzet(const ClustererConfig& cfg, int dims) {
  const auto g = som_grid(cfg);
  if (!g) return g.error();
  TouzetParams p;
  p.grid = g.value();
  p.alpha_winner = cfg.alpha_winner;
  p.alpha_neighbour = cfg.alpha_neighbour;
  p.init = cfg.init;
  p.seed = cfg.seed;
  return std::unique_ptr<Clusterer>(std::make_unique<TouzetSom>(dims, p));
}

Result<std::unique_ptr<Clusterer>> make_kohonen(const ClustererConfig& cfg, int dims) {
  const auto g = som_grid(cfg);
  if (!g) return g.error();
  KohonenParams p;
  p.grid = g.value();
  p.alpha_initial = cfg.kohonen_alpha_initial;
  p.alpha_final = cfg.kohonen_alpha_final;
  p.decay_steps = cfg.kohonen_decay_steps;
  p.init = cfg.init;
  p.seed = cfg.seed;
  return std::unique_ptr<Clusterer>(std::make_unique<KohonenSom>(dims, p));
}

Result<std::unique_ptr<Clusterer>> make_bsoc(const ClustererConfig& cfg, int dims) {
  if (cfg.nodes > Bsoc::kMaxNodes) {
    return make_error(fmt::format("memory.nodes: BSOC holds at most {} nodes, got {}", Bsoc::kMaxNodes, cfg.nodes), 2);
  }
  return std::unique_ptr<Clusterer>(std::make_unique<Bsoc>(dims, cfg.nodes, cfg.bsoc_merge, cfg.bsoc_keep_norm));
}

Result<Grid> som_grid(const ClustererConfig& cfg) {
  if (cfg.grid_width > 0 && cfg.nodes % static_cast<std::uint32_t>(cfg.grid_width) != 0) {
    return make_error(fmt::format("memory.grid_width {} does not divide memory.nodes {}", cfg.grid_width, cfg.nodes), 2);
  }
  return grid_for(cfg.nodes, cfg.grid_width);
}

Result<std::unique_ptr<Clusterer>> make_clusterer(const ClustererConfig& cfg, int dims, const std::string& feature_tag,
                                                  std::span<const ClustererEntry> registry) {
  if (cfg.nodes < 1) return make_error("memory.nodes must be at least 1", 2);
  if (dims < 1) return make_error("feature dimensions must be at least 1", 2);
  const ClustererEntry* e = find_clusterer(registry, cfg.kind);
  if (!e) return make_error(fmt::format("no clusterer with id {} is built in", static_cast<int>(cfg.kind)), 2);
  auto made = e->make(cfg, dims);
  if (!made) return made;
  if (made.value()->kind() != e->id)
    return make_error(fmt::format("clusterer {} made a clusterer of id {}, not its own {}", e->name,
                                  static_cast<int>(made.value()->kind()), static_cast<int>(e->id)));
  made.value()->set_feature_tag(feature_tag);
  if (cfg.alignment.max_shift > 0 && !made.value()->set_alignment(cfg.alignment)) {
    return make_error(fmt::format("memory.max_shift {} needs features at least {} columns wide (features are {}x{}x{} = {} values, "
                                  "the memory {})",
                                  cfg.alignment.max_shift, cfg.alignment.max_shift + 1, cfg.alignment.width,
                                  cfg.alignment.height, cfg.alignment.channels,
                                  cfg.alignment.width * cfg.alignment.height * cfg.alignment.channels, dims),
                      2);
  }
  return made;
}

void add_capacity_schema(ConfigSchema& s) {
  // One key for every component whose ids are the memory's (the clustering
  // and the planner); a planner whose value differs from the running
  // memory's capacity is refused at run time (memory/info).
  s.add_int("memory.nodes", 1024, 1, 4096,
            "number of nodes of the memory (BSOC: the bound M; about 2.5x the places x headings the robot will see); "
            "the clustering and the planner read the same key");
}

void add_memory_schema(ConfigSchema& s, std::span<const ClustererEntry> registry) {
  // Default: BSOC with Ward merges and 1024 nodes (memory.nodes), the
  // configuration that reaches the most goals on the shipped worlds (the
  // docs/memory-experiments.md says why, and what larger worlds want: "1024 nodes").
  std::vector<std::string> names;
  std::string help;
  for (const auto& e : registry) {
    names.emplace_back(e.name);
    help += fmt::format("{}{}: {}", help.empty() ? "" : "; ", e.name, e.help);
  }
  s.add_string("memory.clusterer", "bsoc", help, names);
  for (const auto& e : registry)
    if (e.add_keys) e.add_keys(s);
  add_capacity_schema(s);
  s.add_string("memory.bsoc_merge", "ward",
               "BSOC: which edge merges: distance (noisy repeats first), count (max(n_a, n_b) x distance, as published) "
               "or ward (sqrt(n_a n_b / (n_a + n_b)) x distance: a stray view joins its place before two places join)",
               {"distance", "count", "ward"});
  s.add_bool("memory.bsoc_keep_norm", true, "BSOC: a merged prototype keeps its members' mean length (spherical merge)");
  s.add_int("memory.max_shift", 0, 0, 16,
            "shift-tolerant matching: the most feature columns a view may slide sideways and still match (0 = plain distance)");
  s.add_int("memory.grid_width", 0, 0, 4096, "SOM grid width (0 = as square as possible)");
  s.add_double("memory.alpha_winner", 0.9, 0.0, 1.0, "Touzet: winner learning rate");
  s.add_double("memory.alpha_neighbour", 0.4, 0.0, 1.0, "Touzet: cardinal neighbours' learning rate");
  s.add_double("memory.kohonen_alpha_initial", 0.5, 0.0, 1.0, "Kohonen: initial learning rate");
  s.add_double("memory.kohonen_alpha_final", 0.02, 0.0, 1.0, "Kohonen: final learning rate");
  s.add_int("memory.kohonen_decay_steps", 5000, 1, 1'000'000'000, "Kohonen: steps over which rate and radius decay");
  s.add_string("memory.init", "first", "SOM initialisation: first inputs or seeded random", {"first", "random"});
  s.add_int("memory.seed", 1, 0, std::numeric_limits<std::int32_t>::max(), "seed for random initialisation");
  std::vector<std::string> kinds;
  std::string kinds_help;
  for (const auto& k : builtin_feature_kinds()) {
    kinds.emplace_back(k.name);
    kinds_help += fmt::format("{}{}: {}", kinds_help.empty() ? "" : "; ", k.name, k.help);
  }
  s.add_string("features.kind", "hog", kinds_help, kinds);
  s.add_int("features.width", 0, 0, 320, "pixels: feature image width; hog: cells across (0 = 32 pixels or 3 cells)");
  s.add_int("features.height", 0, 0, 240, "pixels: feature image height; hog: cells down (0 = 24 pixels or 3 cells)");
  s.add_int("features.hog_cell", 16, 2, 128, "hog: pixels per cell side of the working image");
  s.add_int("features.hog_bins", 9, 2, 36, "hog: orientation bins over 0-180 degrees");
  s.add_double("features.hog_blur", 2.3, 0.0, 20.0, "hog: Gaussian std-dev in working pixels before the gradients (0 = none)");
  s.add_double("features.hog_color", 0.5, 0.0, 10.0, "hog: weight of each cell's chroma against its edges (0 = edges only)");
  s.add_string("features.color", "grey", "feature colour space", {"grey", "yuv"});
  s.add_string("features.normalize", "patch", "patch: SeqSLAM patch normalisation (robust to lighting); none: raw [0, 1]",
               {"patch", "none"});
  s.add_double("features.blur", 0.0, 0.0, 20.0, "Gaussian blur std-dev in feature pixels before normalising (0 = none)");
  s.add_int("features.patch", 8, 1, 240, "patch normalisation block size (feature pixels)");
  s.add_double("features.flat_std", 0.02, 1e-4, 1.0, "std-dev floor of a block ([0, 1] units): flatter blocks are not amplified");
  s.add_int("memory.whiten_pairs", 250, 0, 100000,
            "once this many spin-away-and-back pairs of views are seen, map the features by the inverse square root of their "
            "within-place scatter, so where the body came to rest counts for less (0 = off; kept in the memory file)");
  s.add_double("memory.whiten_lambda", 0.1, 0.0, 100.0, "the whitening's regularisation, a fraction of the mean variance");
  s.add_double("memory.whiten_trim", 0.2, 0.0, 0.9, "the whitening leaves out this fraction of the pairs, the farthest (spins that slipped)");
}

WhitenConfig whiten_config_from(const Config& c) {
  WhitenConfig w;
  w.pairs = static_cast<std::uint32_t>(c.get_int("memory.whiten_pairs"));
  w.lambda = c.get_double("memory.whiten_lambda");
  w.trim = c.get_double("memory.whiten_trim");
  return w;
}

ClustererConfig clusterer_config_from(const Config& c, std::span<const ClustererEntry> registry) {
  ClustererConfig k;
  const ClustererEntry* e = find_clusterer(registry, c.get_string("memory.clusterer"));
  if (e) {  // the schema's choices are the registry's names
    k.kind = e->id;
    if (e->add_keys) {
      ConfigSchema own;
      e->add_keys(own);
      for (const auto& f : own.fields()) k.params[f.key] = c.get_string(f.key);  // the normalised text of any key
    }
  }
  k.nodes = static_cast<std::uint32_t>(c.get_int("memory.nodes"));
  k.grid_width = static_cast<int>(c.get_int("memory.grid_width"));
  k.alpha_winner = static_cast<float>(c.get_double("memory.alpha_winner"));
  k.alpha_neighbour = static_cast<float>(c.get_double("memory.alpha_neighbour"));
  k.kohonen_alpha_initial = static_cast<float>(c.get_double("memory.kohonen_alpha_initial"));
  k.kohonen_alpha_final = static_cast<float>(c.get_double("memory.kohonen_alpha_final"));
  k.kohonen_decay_steps = static_cast<std::uint64_t>(c.get_int("memory.kohonen_decay_steps"));
  k.init = c.get_string("memory.init") == "random" ? SomInit::Random : SomInit::FirstInputs;
  k.seed = static_cast<std::uint64_t>(c.get_int("memory.seed"));
  k.bsoc_keep_norm = c.get_bool("memory.bsoc_keep_norm");
  const std::string merge = c.get_string("memory.bsoc_merge");
  k.bsoc_merge = merge == "count" ? BsocMerge::Count : merge == "ward" ? BsocMerge::Ward : BsocMerge::Distance;
  const FeatureConfig f = feature_config_from(c);
  k.alignment = Alignment{f.width, f.height, f.channels(), static_cast<int>(c.get_int("memory.max_shift"))};
  return k;
}

FeatureConfig feature_config_from(const Config& c) {
  FeatureConfig f;
  const FeatureKindEntry* kind = find_feature_kind(builtin_feature_kinds(), c.get_string("features.kind"));
  if (kind) f.kind = kind->id;  // the schema's choices are the registry's names
  f.hog_cell = static_cast<int>(c.get_int("features.hog_cell"));
  f.hog_bins = static_cast<int>(c.get_int("features.hog_bins"));
  f.hog_blur = static_cast<float>(c.get_double("features.hog_blur"));
  f.hog_color = static_cast<float>(c.get_double("features.hog_color"));
  f.width = static_cast<int>(c.get_int("features.width"));
  f.height = static_cast<int>(c.get_int("features.height"));
  if (kind) kind->default_size(f);
  f.color = c.get_string("features.color") == "yuv" ? FeatureColor::Yuv : FeatureColor::Grey;
  f.normalize = c.get_string("features.normalize") == "none" ? FeatureNorm::None : FeatureNorm::Patch;
  f.patch = static_cast<int>(c.get_int("features.patch"));
  f.blur = static_cast<float>(c.get_double("features.blur"));
  f.flat_std = static_cast<float>(c.get_double("features.flat_std"));
  return f;
}

Status save_clusterer(const std::string& path, const Clusterer& c) {
  return persist::save_atomic(path, "clusterer", c.serialize());
}

Status load_clusterer(const std::string& path, Clusterer& c) {
  auto payload = persist::load_blob(path, "clusterer");
  if (!payload) return payload.error();
  // Deserialize into the live object only after every check passed: the
  // checks come first inside deserialize(), and state changes only at its end.
  return c.deserialize(*payload, "memory file " + path);
}

double quantization_error(const Clusterer& c, const std::vector<float>& samples, int dims) {
  const std::size_t n = samples.size() / static_cast<std::size_t>(dims);
  if (n == 0 || c.node_count() == 0) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += c.classify(&samples[i * static_cast<std::size_t>(dims)]).distance;
  return sum / static_cast<double>(n);
}

double topographic_error(const Clusterer& c, const std::vector<float>& samples, int dims) {
  const std::size_t n = samples.size() / static_cast<std::size_t>(dims);
  if (!c.has_topology() || n == 0 || c.node_count() < 2) return std::numeric_limits<double>::quiet_NaN();
  std::size_t bad = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Match a, b;
    c.classify2(&samples[i * static_cast<std::size_t>(dims)], a, b);
    if (!c.adjacent(a.node, b.node)) ++bad;
  }
  return static_cast<double>(bad) / static_cast<double>(n);
}

}  // namespace engram::clustering
