#include "engram/clustering/kohonen_som.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

namespace engram::clustering {

KohonenSom::KohonenSom(int dims, const KohonenParams& p)
    : Clusterer(ClustererKind::Kohonen, dims, static_cast<std::uint32_t>(p.grid.width * p.grid.height)), p_(p) {
  if (p_.sigma_initial <= 0) p_.sigma_initial = static_cast<float>(std::max(p_.grid.width, p_.grid.height)) / 2.0f;
  if (p_.init == SomInit::Random) {
    random_init(protos_, capacity_, p_.seed);
    node_count_ = capacity_;
  }
}

float KohonenSom::alpha_at(std::uint64_t step) const noexcept {
  const double t = std::min(1.0, static_cast<double>(step) / static_cast<double>(std::max<std::uint64_t>(1, p_.decay_steps)));
  return static_cast<float>(p_.alpha_initial * std::pow(p_.alpha_final / p_.alpha_initial, t));
}

float KohonenSom::sigma_at(std::uint64_t step) const noexcept {
  const double t = std::min(1.0, static_cast<double>(step) / static_cast<double>(std::max<std::uint64_t>(1, p_.decay_steps)));
  return static_cast<float>(p_.sigma_initial * std::pow(p_.sigma_final / p_.sigma_initial, t));
}

Match KohonenSom::learn(const float* x) noexcept {
  const std::uint64_t step = steps_++;
  if (node_count_ < capacity_) {
    const std::uint32_t n = node_count_++;
    copy_row(protos_, n, x, dims_);
    counts_[n] = 1;
    ++version_;
    return Match{n, 0.0f};
  }
  const Match m = classify(x);
  x = aligned_input(m.node, x);  // the input as aligned to its winner (alignment on)
  const float alpha = alpha_at(step), sigma = sigma_at(step);
  const int reach = static_cast<int>(std::ceil(3.0f * sigma));
  const int gx = p_.grid.x(m.node), gy = p_.grid.y(m.node);
  const float inv = 1.0f / (2.0f * sigma * sigma);
  for (int y = std::max(0, gy - reach); y <= std::min(p_.grid.height - 1, gy + reach); ++y) {
    for (int xx = std::max(0, gx - reach); xx <= std::min(p_.grid.width - 1, gx + reach); ++xx) {
      const float d2 = static_cast<float>((xx - gx) * (xx - gx) + (y - gy) * (y - gy));
      const float h = std::exp(-d2 * inv);
      if (h < 1e-3f) continue;
      pull(static_cast<std::uint32_t>(y * p_.grid.width + xx), x, alpha * h);
    }
  }
  ++counts_[m.node];
  return m;
}

void KohonenSom::save_params(persist::BlobWriter& w) const {
  w.put<std::int32_t>(p_.grid.width);
  w.put<std::int32_t>(p_.grid.height);
}

Status KohonenSom::load_params(persist::BlobReader& r) {
  std::int32_t w = 0, h = 0;
  for (Status st : {r.get(w), r.get(h)})
    if (!st) return st;
  if (w != p_.grid.width || h != p_.grid.height) {
    return make_error(fmt::format("{}: grid {}x{} in the file, {}x{} configured", r.what(), w, h, p_.grid.width,
                                  p_.grid.height));
  }
  return {};
}

}  // namespace engram::clustering
