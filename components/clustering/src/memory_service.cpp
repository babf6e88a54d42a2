#include "engram/clustering/memory_service.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <opencv2/imgcodecs.hpp>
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
  s->watch_x_.assign(s->x_.size(), 0.0f);
  s->whiten_ = std::make_unique<Whitener>(s->fx_->dims(), cfg.whiten);
  s->exemplars_.assign(static_cast<std::size_t>(s->memory_->capacity()) * kExemplarBytes, 0);
  s->exemplar_dist_.assign(s->memory_->capacity(), std::numeric_limits<float>::infinity());
  s->memory_->add_merge_listener(s.get());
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
  std::fill(exemplar_dist_.begin(), exemplar_dist_.end(), std::numeric_limits<float>::infinity());  // the file keeps no images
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
  const std::uint32_t nodes_before = memory_->node_count();
  fresh_ = kNoNode;
  out.best = learning ? memory_->learn(x_.data()) : memory_->classify(x_.data());
  if (learning && fresh_ == kNoNode && memory_->node_count() > nodes_before) fresh_ = memory_->node_count() - 1;
  if (learning) keep_exemplar(frame, out.best);
  out.learned = learning;
  out.node_count = memory_->node_count();
  out.memory_version = memory_->version();
  out.match_count = memory_->last_matches(std::span(out.matches.data(), out.matches.size()));
  out.goal_found = false;
  if (watching_) check_watch(out);
  return true;
}

void MemoryService::watch_goal(std::uint64_t goal_seq, const float* x_mapped) noexcept {
  watching_ = cfg_.goal_match_max > 0 && x_mapped != nullptr;
  if (!watching_) return;
  std::memcpy(watch_x_.data(), x_mapped, watch_x_.size() * sizeof(float));
  watch_seq_ = goal_seq;
}

GoalAnswer MemoryService::answer_and_watch(const GoalRequest& r) noexcept {
  const GoalAnswer a = answer(r);
  if (a.unknown_place) watch_goal(r.goal_seq, goal_x_.data());  // answer() left the picture's mapped features there
  else watching_ = false;
  return a;
}

void MemoryService::check_watch(PerceptResult& out) noexcept {
  // The view's nearest node, as near the picture as a goal must be to be
  // known: the robot is where the picture was taken.
  const std::uint32_t n = out.best.node;
  if (n >= memory_->node_count()) return;
  const float* p = memory_->prototype(n);
  double d2 = 0;
  for (std::size_t k = 0; k < watch_x_.size(); ++k) {
    const double e = static_cast<double>(p[k]) - watch_x_[k];
    d2 += e * e;
  }
  const auto d = static_cast<float>(std::sqrt(d2));
  if (!(d <= cfg_.goal_match_max)) return;
  watching_ = false;
  found_ = GoalAnswer{};
  found_.goal_seq = watch_seq_;
  found_.memory_version = memory_->version();
  found_.valid = true;
  found_.node = n;
  found_.distance = d;
  out.goal_found = true;
}

const std::uint8_t* MemoryService::exemplar(std::uint32_t i) const noexcept {
  if (i >= exemplar_dist_.size() || i >= memory_->node_count() || !std::isfinite(exemplar_dist_[i])) return nullptr;
  return exemplars_.data() + static_cast<std::size_t>(i) * kExemplarBytes;
}

void MemoryService::on_merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept {
  const auto cap = static_cast<std::uint32_t>(exemplar_dist_.size());
  if (kept >= cap || removed >= cap) return;
  if (moved >= cap) fresh_ = removed;  // the frame being learned is a node of its own, at `removed`
  // kept stands for both now: the more typical of their two exemplars.
  if (exemplar_dist_[removed] < exemplar_dist_[kept]) {
    std::memcpy(exemplars_.data() + kept * kExemplarBytes, exemplars_.data() + removed * kExemplarBytes, kExemplarBytes);
    exemplar_dist_[kept] = exemplar_dist_[removed];
  }
  // removed is moved's id now (or a fresh node's, with none yet).
  if (moved < cap && moved != removed) {
    std::memcpy(exemplars_.data() + removed * kExemplarBytes, exemplars_.data() + moved * kExemplarBytes, kExemplarBytes);
    exemplar_dist_[removed] = exemplar_dist_[moved];
    exemplar_dist_[moved] = std::numeric_limits<float>::infinity();
  } else {
    exemplar_dist_[removed] = std::numeric_limits<float>::infinity();
  }
}

void MemoryService::keep_exemplar(const Image& f, const Match& best) noexcept {
  // The node the frame is nearest, when the frame is more typical of it than
  // its exemplar; and a node the frame made, which may never be the nearest
  // of any frame (a copy of an older node).
  const bool for_best = best.node < exemplar_dist_.size() && best.distance <= exemplar_dist_[best.node];
  const bool for_fresh = fresh_ < exemplar_dist_.size() && fresh_ != best.node && !std::isfinite(exemplar_dist_[fresh_]);
  if (!for_best && !for_fresh) return;
  if (f.width <= 0 || f.height <= 0 || !f.data) return;
  const std::size_t need = static_cast<std::size_t>(f.width) * f.height * (f.format == PixelFormat::Rgb8 ? 3 : f.format == PixelFormat::Yuyv ? 2 : 1);
  if (f.size < need) return;
  // A box average of each tile's share of the frame, no allocation.
  const std::uint32_t slot = for_best ? best.node : fresh_;
  std::uint8_t* out = exemplars_.data() + static_cast<std::size_t>(slot) * kExemplarBytes;
  for (int ty = 0; ty < kExemplarH; ++ty) {
    const int y0 = ty * f.height / kExemplarH, y1 = std::max(y0 + 1, (ty + 1) * f.height / kExemplarH);
    for (int tx = 0; tx < kExemplarW; ++tx) {
      const int x0 = tx * f.width / kExemplarW, x1 = std::max(x0 + 1, (tx + 1) * f.width / kExemplarW);
      std::uint32_t r = 0, g = 0, b = 0, n = 0;
      for (int y = y0; y < y1; ++y) {
        const std::uint8_t* row = f.data + static_cast<std::size_t>(y) * f.width * (f.format == PixelFormat::Rgb8 ? 3 : f.format == PixelFormat::Yuyv ? 2 : 1);
        for (int x = x0; x < x1; ++x, ++n) {
          if (f.format == PixelFormat::Rgb8) {
            r += row[3 * x];
            g += row[3 * x + 1];
            b += row[3 * x + 2];
          } else if (f.format == PixelFormat::Yuyv) {
            // Y0 U Y1 V per two pixels (BT.601, integer).
            const int Y = row[2 * x], U = row[(2 * x & ~3) + 1] - 128, V = row[(2 * x & ~3) + 3] - 128;
            r += static_cast<std::uint32_t>(std::clamp(Y + (1436 * V >> 10), 0, 255));
            g += static_cast<std::uint32_t>(std::clamp(Y - ((352 * U + 731 * V) >> 10), 0, 255));
            b += static_cast<std::uint32_t>(std::clamp(Y + (1815 * U >> 10), 0, 255));
          } else {
            r += row[x];
            g += row[x];
            b += row[x];
          }
        }
      }
      std::uint8_t* px = out + (static_cast<std::size_t>(ty) * kExemplarW + tx) * 3;
      px[0] = static_cast<std::uint8_t>(r / n);
      px[1] = static_cast<std::uint8_t>(g / n);
      px[2] = static_cast<std::uint8_t>(b / n);
    }
  }
  if (for_best) exemplar_dist_[best.node] = best.distance;
  if (for_fresh) {
    if (for_best) std::memcpy(exemplars_.data() + static_cast<std::size_t>(fresh_) * kExemplarBytes, out, kExemplarBytes);
    // The frame's distance to the node it made (0 when the node is the frame).
    exemplar_dist_[fresh_] = std::max(0.0f, best.node == fresh_ ? best.distance : 0.0f);
  }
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
        if (a.valid) a.match_count = memory_->last_matches(std::span(a.matches.data(), a.matches.size()));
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
  v.exemplars.assign(static_cast<std::size_t>(memory_->capacity()) * kExemplarBytes, 0);
  v.has_exemplar.assign(memory_->capacity(), 0);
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
    const std::uint8_t* e = exemplar(i);
    if (i < v.has_exemplar.size() && v.exemplars.size() >= (static_cast<std::size_t>(i) + 1) * kExemplarBytes) {
      v.has_exemplar[i] = e != nullptr;
      if (e) std::memcpy(v.exemplars.data() + static_cast<std::size_t>(i) * kExemplarBytes, e, kExemplarBytes);
    }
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

bool encode_exemplars(const ViewSnapshot& v, std::uint32_t n, std::vector<std::uint8_t>& jpeg, std::size_t max_bytes,
                      std::uint32_t& cols) {
  n = std::min<std::uint32_t>(n, static_cast<std::uint32_t>(v.has_exemplar.size()));
  if (n == 0 || v.exemplars.size() < n * kExemplarBytes ||
      std::none_of(v.has_exemplar.begin(), v.has_exemplar.begin() + n, [](std::uint8_t h) { return h != 0; }))
    return false;
  cols = static_cast<std::uint32_t>(std::ceil(std::sqrt(static_cast<double>(n))));
  const std::uint32_t rows = (n + cols - 1) / cols;
  cv::Mat grid(static_cast<int>(rows) * kExemplarH, static_cast<int>(cols) * kExemplarW, CV_8UC3, cv::Scalar(0, 0, 0));
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!v.has_exemplar[i]) continue;
    const cv::Mat rgb(kExemplarH, kExemplarW, CV_8UC3, const_cast<std::uint8_t*>(v.exemplars.data() + i * kExemplarBytes));
    cv::Mat tile = grid(cv::Rect(static_cast<int>(i % cols) * kExemplarW, static_cast<int>(i / cols) * kExemplarH, kExemplarW, kExemplarH));
    cv::cvtColor(rgb, tile, cv::COLOR_RGB2BGR);  // imencode takes BGR
  }
  for (int quality : {90, 75, 50, 30}) {
    if (!cv::imencode(".jpg", grid, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality})) return false;
    if (jpeg.size() <= max_bytes) return true;
  }
  return false;
}

}  // namespace engram::clustering
