#include "engram/clustering/clusterer.hpp"
#include "engram/clustering/clusterer_registry.hpp"

#include <fmt/core.h>

#include <algorithm>

namespace engram::clustering {

const char* to_string(ClustererKind k) noexcept {
  const ClustererEntry* e = find_clusterer(builtin_clusterers(), k);
  return e ? e->name : "?";
}

bool parse_clusterer_kind(const std::string& s, ClustererKind& out) noexcept {
  const ClustererEntry* e = find_clusterer(builtin_clusterers(), s);
  if (e) out = e->id;
  return e != nullptr;
}

Clusterer::Clusterer(ClustererKind kind, int dims, std::uint32_t capacity, std::uint32_t extra_rows)
    : kind_(kind),
      dims_(dims),
      capacity_(capacity),
      protos_(Prototypes::Zero(capacity + extra_rows, dims)),
      counts_(capacity + extra_rows, 0),
      dist2_(Vec::Zero(capacity + extra_rows)),
      feature_map_(Eigen::MatrixXf::Identity(dims, dims)) {}

bool Clusterer::set_alignment(const Alignment& a) {
  if (a.max_shift < 0 || a.max_shift > 127) return false;
  if (a.max_shift > 0 && (a.width <= a.max_shift || a.height <= 0 || a.channels <= 0 ||
                          a.width * a.height * a.channels != dims_)) {
    return false;
  }
  align_ = a;
  const auto d = static_cast<std::size_t>(dims_);
  shifted_.assign(a.max_shift > 0 ? static_cast<std::size_t>(2 * a.max_shift + 1) * d : 0, 0.0f);
  shift_.assign(static_cast<std::size_t>(dist2_.size()), 0);
  aligned_.assign(a.max_shift > 0 ? d : 0, 0.0f);
  return true;
}

const float* Clusterer::aligned_input(std::uint32_t node, const float* x) noexcept {
  if (align_.max_shift == 0 || node >= node_count_) return x;
  const auto d = static_cast<std::size_t>(dims_);
  const auto k = static_cast<std::size_t>(shift_[node] + align_.max_shift);
  std::copy(shifted_.data() + k * d, shifted_.data() + (k + 1) * d, aligned_.data());
  return aligned_.data();
}

Match Clusterer::classify(const float* x) const noexcept {
  Match m;
  if (node_count_ == 0) return m;
  if (align_.max_shift > 0) {
    // The input shifted by every s, edge columns repeated; then each node's
    // distance is the least over the copies.
    const int S = align_.max_shift;
    const auto d = static_cast<std::size_t>(dims_);
    for (int s = -S; s <= S; ++s) shift_columns(align_, x, s, shifted_.data() + static_cast<std::size_t>(s + S) * d);
    std::uint32_t best = 0;
    float best_d2 = std::numeric_limits<float>::infinity();
    for (std::uint32_t i = 0; i < node_count_; ++i) {
      const ConstVecMap p(protos_.row(i).data(), dims_);
      float d2 = std::numeric_limits<float>::infinity();
      int bs = 0;
      // Shift 0 first, so that a tie keeps the unshifted input.
      for (int k = 0; k <= 2 * S; ++k) {
        const int s = k == 0 ? 0 : (k % 2 == 1 ? (k + 1) / 2 : -(k / 2));
        const float v = (ConstVecMap(shifted_.data() + static_cast<std::size_t>(s + S) * d, dims_) - p).squaredNorm();
        if (v < d2) {
          d2 = v;
          bs = s;
        }
      }
      dist2_[i] = d2;
      shift_[i] = static_cast<std::int8_t>(bs);
      if (d2 < best_d2) {
        best_d2 = d2;
        best = i;
      }
    }
    m.node = best;
    m.distance = std::sqrt(best_d2);
    return m;
  }
  // Row by row over contiguous memory: Eigen vectorises each squaredNorm.
  for (std::uint32_t i = 0; i < node_count_; ++i) dist2_[i] = squared_distance(i, x);
  return nearest();
}

float Clusterer::squared_distance(std::uint32_t i, const float* x) const noexcept {
  return (ConstVecMap(protos_.row(i).data(), dims_) - ConstVecMap(x, dims_)).squaredNorm();
}

Match Clusterer::nearest() const noexcept {
  Match m;
  std::uint32_t best = 0;
  float best_d2 = std::numeric_limits<float>::infinity();
  for (std::uint32_t i = 0; i < node_count_; ++i) {
    const float d2 = dist2_[i];
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  m.node = best;
  m.distance = std::sqrt(best_d2);
  return m;
}

Match Clusterer::reclassify(const float* x, std::uint32_t a, std::uint32_t b) noexcept {
  if (align_.max_shift > 0 || node_count_ == 0) return classify(x);
  if (a < node_count_) dist2_[a] = squared_distance(a, x);
  if (b < node_count_) dist2_[b] = squared_distance(b, x);
  return nearest();
}

std::size_t Clusterer::last_matches(std::span<Match> out) const noexcept {
  std::size_t used = 0;
  for (std::uint32_t i = 0; i < node_count_; ++i) {
    const float d2 = dist2_[i];
    if (used < out.size()) {
      out[used++] = Match{i, d2};
    } else if (used > 0 && d2 < out[used - 1].distance) {
      out[used - 1] = Match{i, d2};
    } else {
      continue;
    }
    for (std::size_t k = used - 1; k > 0 && out[k].distance < out[k - 1].distance; --k) std::swap(out[k], out[k - 1]);
  }
  for (std::size_t k = 0; k < used; ++k) out[k].distance = std::sqrt(out[k].distance);
  return used;
}

void Clusterer::classify2(const float* x, Match& best, Match& second) const noexcept {
  best = classify(x);  // fills dist2_
  second = Match{};
  for (std::uint32_t i = 0; i < node_count_; ++i) {
    if (i == best.node) continue;
    const float d = std::sqrt(dist2_[i]);
    if (d < second.distance) second = Match{i, d};
  }
}

bool Clusterer::adjacent(std::uint32_t, std::uint32_t) const noexcept { return false; }

void Clusterer::transform_prototypes(const Eigen::MatrixXf& W) {
  protos_ = (protos_ * W.transpose()).eval();
  feature_map_ = has_map_ ? Eigen::MatrixXf(W * feature_map_) : W;
  has_map_ = true;
  on_loaded();
}

namespace {
// A memory whose features go through a map (Whitener) ends with this
// section; a memory without one ends as before, so its file is the same.
constexpr std::uint32_t kFeatureMapMark = 0x50414D46u;  // "FMAP"
}  // namespace

std::vector<char> Clusterer::serialize() const {
  persist::BlobWriter w;
  w.put<std::uint8_t>(static_cast<std::uint8_t>(kind_));
  w.put<std::int32_t>(dims_);
  w.put<std::uint32_t>(capacity_);
  w.put<std::uint32_t>(node_count_);
  w.put<std::uint64_t>(steps_);
  w.put<std::uint64_t>(version_);
  w.put_string(feature_tag_);
  save_params(w);
  w.put_array(protos_.data(), static_cast<std::size_t>(node_count_) * static_cast<std::size_t>(dims_));
  w.put_array(counts_.data(), node_count_);
  if (has_map_) {
    w.put<std::uint32_t>(kFeatureMapMark);
    w.put_array(feature_map_.data(), static_cast<std::size_t>(feature_map_.size()));
  }
  return w.bytes();
}

Status Clusterer::deserialize(const std::vector<char>& payload, const std::string& what) {
  persist::BlobReader r(payload.data(), payload.size(), what);
  std::uint8_t kind = 0;
  std::int32_t dims = 0;
  std::uint32_t capacity = 0, count = 0;
  std::uint64_t steps = 0, version = 0;
  if (auto st = r.get(kind); !st) return st;
  if (auto st = r.get(dims); !st) return st;
  if (auto st = r.get(capacity); !st) return st;
  if (auto st = r.get(count); !st) return st;
  if (auto st = r.get(steps); !st) return st;
  if (auto st = r.get(version); !st) return st;
  std::string tag;
  if (auto st = r.get_string(tag, 256); !st) return st;
  if (tag != feature_tag_) {
    return make_error(fmt::format("{}: learned with features \"{}\", configured \"{}\" (same features needed to read it)",
                                  what, tag, feature_tag_));
  }
  if (kind != static_cast<std::uint8_t>(kind_)) {
    const ClustererEntry* e = find_clusterer(builtin_clusterers(), static_cast<ClustererKind>(kind));
    const std::string file_kind = e ? e->name : fmt::format("unknown (id {})", kind);
    return make_error(fmt::format("{}: holds a {} memory, this clusterer is {}", what, file_kind, to_string(kind_)));
  }
  if (dims != dims_) return make_error(fmt::format("{}: feature dimensions {} in the file, {} configured", what, dims, dims_));
  if (capacity != capacity_) {
    return make_error(fmt::format("{}: {} nodes in the file, {} configured", what, capacity, capacity_));
  }
  if (count > capacity) return make_error(fmt::format("{}: {} nodes in use of {}: damaged", what, count, capacity));
  if (auto st = load_params(r); !st) return st;
  std::vector<float> protos;
  std::vector<std::uint64_t> counts;
  if (auto st = r.get_array(protos, static_cast<std::size_t>(capacity) * static_cast<std::size_t>(dims)); !st) return st;
  if (auto st = r.get_array(counts, capacity); !st) return st;
  if (protos.size() != static_cast<std::size_t>(count) * static_cast<std::size_t>(dims) || counts.size() != count) {
    return make_error(fmt::format("{}: prototype or count arrays do not match {} nodes", what, count));
  }
  Eigen::MatrixXf map;
  if (!r.at_end()) {
    std::uint32_t mark = 0;
    if (auto st = r.get(mark); !st) return st;
    if (mark != kFeatureMapMark) return make_error(fmt::format("{}: unexpected bytes after the memory", what));
    std::vector<float> m;
    const auto want = static_cast<std::size_t>(dims) * static_cast<std::size_t>(dims);
    if (auto st = r.get_array(m, want); !st) return st;
    if (m.size() != want) return make_error(fmt::format("{}: its feature map holds {} values, {} x {} expected", what, m.size(), dims, dims));
    for (float v : m)
      if (!std::isfinite(v)) return make_error(fmt::format("{}: its feature map holds a non-finite value", what));
    map = Eigen::Map<const Eigen::MatrixXf>(m.data(), dims, dims);
    if (!r.at_end()) return make_error(fmt::format("{}: unexpected bytes after the feature map", what));
  }
  // Features are scaled to [0, 1] or patch-normalised (a few units); a value
  // beyond this bound is damage, and its squared distances would overflow.
  constexpr float kMaxMagnitude = 1e6f;
  for (float v : protos) {
    if (!std::isfinite(v)) return make_error(fmt::format("{}: a prototype holds a non-finite value", what));
    if (std::abs(v) > kMaxMagnitude) {
      return make_error(fmt::format("{}: a prototype holds {}, beyond any feature value (damaged)", what, v));
    }
  }
  node_count_ = count;
  steps_ = steps;
  version_ = version;
  has_map_ = map.size() > 0;
  feature_map_ = has_map_ ? map : Eigen::MatrixXf::Identity(dims_, dims_);
  protos_.setZero();
  std::fill(counts_.begin(), counts_.end(), 0);
  if (count > 0) {
    protos_.topRows(count) = Eigen::Map<const Prototypes>(protos.data(), count, dims);
    std::copy(counts.begin(), counts.end(), counts_.begin());
  }
  on_loaded();
  return {};
}

}  // namespace engram::clustering
