#include "engram/clustering/touzet_som.hpp"

#include <fmt/core.h>

#include <random>

namespace engram::clustering {

void random_init(Prototypes& protos, std::uint32_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (std::uint32_t i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < protos.cols(); ++j) protos(i, j) = u(rng);
}

void copy_row(Prototypes& protos, std::uint32_t node, const float* x, int dims) noexcept {
  protos.row(node) = Eigen::Map<const Eigen::RowVectorXf>(x, dims);
}

TouzetSom::TouzetSom(int dims, const TouzetParams& p)
    : Clusterer(ClustererKind::Touzet, dims, static_cast<std::uint32_t>(p.grid.width * p.grid.height)), p_(p) {
  if (p_.init == SomInit::Random) {
    random_init(protos_, capacity_, p_.seed);
    node_count_ = capacity_;
  }
}

Match TouzetSom::learn(const float* x) noexcept {
  ++steps_;
  if (node_count_ < capacity_) {  // first-inputs initialisation
    const std::uint32_t n = node_count_++;
    copy_row(protos_, n, x, dims_);
    counts_[n] = 1;
    ++version_;
    return Match{n, 0.0f};
  }
  const Match m = classify(x);
  x = aligned_input(m.node, x);  // the input as aligned to its winner (alignment on)
  const int gx = p_.grid.x(m.node), gy = p_.grid.y(m.node);
  pull(m.node, x, p_.alpha_winner);
  const int W = p_.grid.width, H = p_.grid.height;
  if (gx > 0) pull(m.node - 1, x, p_.alpha_neighbour);
  if (gx + 1 < W) pull(m.node + 1, x, p_.alpha_neighbour);
  if (gy > 0) pull(m.node - static_cast<std::uint32_t>(W), x, p_.alpha_neighbour);
  if (gy + 1 < H) pull(m.node + static_cast<std::uint32_t>(W), x, p_.alpha_neighbour);
  ++counts_[m.node];
  return m;
}

void TouzetSom::save_params(persist::BlobWriter& w) const {
  w.put<std::int32_t>(p_.grid.width);
  w.put<std::int32_t>(p_.grid.height);
  w.put<float>(p_.alpha_winner);
  w.put<float>(p_.alpha_neighbour);
}

Status TouzetSom::load_params(persist::BlobReader& r) {
  std::int32_t w = 0, h = 0;
  float aw = 0, an = 0;
  for (Status st : {r.get(w), r.get(h), r.get(aw), r.get(an)})
    if (!st) return st;
  if (w != p_.grid.width || h != p_.grid.height) {
    return make_error(fmt::format("{}: grid {}x{} in the file, {}x{} configured", r.what(), w, h, p_.grid.width,
                                  p_.grid.height));
  }
  return {};  // learning rates come from the configuration
}

}  // namespace engram::clustering
