#include "engram/clustering/memory_service.hpp"

#include <algorithm>
#include <cstring>

#include <opencv2/imgproc.hpp>

namespace engram::clustering {

Result<std::unique_ptr<MemoryService>> MemoryService::make(const MemoryServiceConfig& cfg) {
  std::unique_ptr<MemoryService> s(new MemoryService());
  s->cfg_ = cfg;
  s->fx_ = std::make_unique<FeatureExtractor>(cfg.features);
  s->goal_fx_ = std::make_unique<FeatureExtractor>(cfg.features);
  auto made = make_clusterer(cfg.clusterer, s->fx_->dims(), s->fx_->tag());
  if (!made) return made.error();
  s->memory_ = std::move(made).value();
  s->x_.assign(static_cast<std::size_t>(s->fx_->dims()), 0.0f);
  s->goal_x_.assign(s->x_.size(), 0.0f);
  s->whiten_ = std::make_unique<Whitener>(s->fx_->dims(), cfg.whiten);
  return s;
}

void MemoryService::add_schema(ConfigSchema& s) {
  s.add_double("memory.goal_match_max", 0.0, 0.0, 1e6,
               "a goal image farther than this from every node is an unknown place (0 = always match)");
}

MemoryServiceConfig MemoryService::config_from(const Config& c) {
  MemoryServiceConfig m;
  m.features = feature_config_from(c);
  m.clusterer = clusterer_config_from(c);
  m.goal_match_max = static_cast<float>(c.get_double("memory.goal_match_max"));
  m.whiten = whiten_config_from(c);
  return m;
}

Status MemoryService::load(const std::string& path) {
  if (auto st = load_clusterer(path, *memory_); !st) return st;
  // A memory learned through a map keeps it: the features go through it again.
  if (const Eigen::MatrixXf* m = memory_->feature_map()) return whiten_->set_matrix(*m);
  return {};
}

bool MemoryService::step(const Image& frame, bool learning, PerceptResult& out, int turn) noexcept {
  out.learned = false;
  if (!fx_->extract(frame.data, frame.size, frame.width, frame.height, frame.format, x_.data())) return false;
  have_view_ = true;
  if (whiten_->active()) {
    whiten_->apply_in_place(x_.data());
  } else if (turn != kNotAnOutcome && whiten_->observe(x_.data(), turn)) {
    // Once: the map from the pairs seen, and the memory mapped with it.
    if (whiten_->estimate()) memory_->transform_prototypes(whiten_->matrix());
    whiten_->apply_in_place(x_.data());
  }
  out.best = learning ? memory_->learn(x_.data()) : memory_->classify(x_.data());
  out.learned = learning;
  out.node_count = memory_->node_count();
  out.memory_version = memory_->version();
  out.match_count = memory_->last_matches(std::span(out.matches.data(), out.matches.size()));
  return true;
}

bool MemoryService::view_features(const Image& image, float* out) noexcept {
  if (!fx_->extract(image.data, image.size, image.width, image.height, image.format, out)) return false;
  whiten_->apply_in_place(out);
  return true;
}

GoalRequest MemoryService::make_goal_request() const {
  GoalRequest r;
  r.x.assign(x_.size(), 0.0f);
  return r;
}

void MemoryService::prepare_goal(GoalKind kind, std::uint64_t goal_seq, std::uint32_t node, const Image* image,
                                 GoalRequest& r) {
  r.goal_seq = goal_seq;
  r.kind = kind;
  r.node = node;
  r.features_ok = false;
  if (kind == GoalKind::Image && image && r.x.size() == x_.size()) {
    r.features_ok = static_cast<bool>(
        goal_fx_->extract(image->data, image->size, image->width, image->height, image->format, r.x.data()));
  }
}

GoalAnswer MemoryService::answer(const GoalRequest& r) const noexcept {
  GoalAnswer a;
  a.goal_seq = r.goal_seq;
  a.memory_version = memory_->version();
  switch (r.kind) {
    case GoalKind::Image:
      if (r.features_ok && r.x.size() == x_.size()) {
        whiten_->apply(r.x.data(), goal_x_.data());  // the map, if any, as for the frames
        const Match m = memory_->classify(goal_x_.data());  // never learned from
        const bool known = cfg_.goal_match_max <= 0 || m.distance <= cfg_.goal_match_max;
        a.valid = m.node != kNoNode && known;
        a.unknown_place = m.node == kNoNode || !known;
        a.node = m.node;
        a.distance = m.distance;
      }
      break;
    case GoalKind::CurrentView:
      if (have_view_) {
        const Match m = memory_->classify(x_.data());
        a.valid = m.node != kNoNode;
        a.node = m.node;
        a.distance = m.distance;
      }
      break;
    case GoalKind::Node:
      a.valid = r.node < memory_->node_count();
      a.node = r.node;
      break;
    case GoalKind::Clear:
      break;
  }
  return a;
}

ViewSnapshot MemoryService::make_view_snapshot() const {
  ViewSnapshot v;
  v.width = cfg_.features.width;
  v.height = cfg_.features.height;
  v.channels = cfg_.features.channels();
  v.counts.assign(memory_->capacity(), 0);
  v.prototypes.assign(static_cast<std::size_t>(memory_->capacity()) * x_.size(), 0.0f);
  return v;
}

void MemoryService::fill_view(ViewSnapshot& v) const noexcept {
  const std::size_t dims = x_.size();
  const std::uint32_t n = std::min<std::uint32_t>(memory_->node_count(), static_cast<std::uint32_t>(v.counts.size()));
  if (v.prototypes.size() < static_cast<std::size_t>(n) * dims) return;
  v.memory_version = memory_->version();
  v.node_count = n;
  for (std::uint32_t i = 0; i < n; ++i) {
    v.counts[i] = memory_->count(i);
    std::memcpy(v.prototypes.data() + static_cast<std::size_t>(i) * dims, memory_->prototype(i), dims * sizeof(float));
  }
}

std::uint32_t render_thumbnails(const ViewSnapshot& v, int tw, int th, std::uint8_t* out, std::uint32_t max_nodes) {
  const std::uint32_t n = std::min(v.node_count, max_nodes);
  const int fw = v.width, fh = v.height, ch = v.channels;
  const std::size_t dims = static_cast<std::size_t>(fw) * fh * ch;
  if (fw <= 0 || fh <= 0 || v.prototypes.size() < n * dims) return 0;
  cv::Mat src(fh, fw, CV_32FC1), thumb(th, tw, CV_32FC1);
  const std::size_t tn = static_cast<std::size_t>(tw) * th;
  for (std::uint32_t i = 0; i < n; ++i) {
    const float* p = v.prototypes.data() + i * dims;
    for (int y = 0; y < fh; ++y)
      for (int x = 0; x < fw; ++x) src.at<float>(y, x) = p[(y * fw + x) * ch];  // grey or Y
    cv::resize(src, thumb, thumb.size(), 0, 0, cv::INTER_AREA);
    const float* t = thumb.ptr<float>(0);
    const auto [lo, hi] = std::minmax_element(t, t + tn);
    const float scale = *hi > *lo ? 255.0f / (*hi - *lo) : 0.0f;
    std::uint8_t* dst = out + i * tn;
    for (std::size_t k = 0; k < tn; ++k)
      dst[k] = static_cast<std::uint8_t>(std::clamp((t[k] - *lo) * scale, 0.0f, 255.0f));
  }
  return n;
}

}  // namespace engram::clustering
