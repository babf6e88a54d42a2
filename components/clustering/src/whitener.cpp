#include "engram/clustering/whitener.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include <fmt/core.h>

namespace engram::clustering {

Whitener::Whitener(int dims, const WhitenConfig& cfg)
    : cfg_(cfg),
      dims_(dims),
      diffs_(static_cast<Eigen::Index>(cfg.pairs), dims),
      prev_(dims),
      prev2_(dims),
      w_(Eigen::MatrixXf::Identity(dims, dims)),
      tmp_(dims) {}

bool Whitener::observe(const float* x, int turn) noexcept {
  if (active_ || cfg_.pairs == 0) return false;
  const Eigen::Map<const Eigen::VectorXf> v(x, dims_);
  bool done = false;
  // Away and back: the turn into the last view and the turn into this one
  // undo each other, so this view and the one before the last are of one place.
  if (have_ >= 2 && turn != 0 && turn_prev_ == -turn && used_ < cfg_.pairs) {
    diffs_.row(used_++) = (v - prev2_).transpose();
    done = used_ == cfg_.pairs;
  }
  prev2_ = prev_;
  prev_ = v;
  turn_prev2_ = turn_prev_;
  turn_prev_ = turn;
  have_ = std::min(have_ + 1, 2);
  return done;
}

Status Whitener::estimate() {
  if (used_ < 2) return make_error(fmt::format("the whitening needs at least 2 spin-away-and-back pairs, {} seen", used_));
  // The farthest `trim` of the pairs are left out (a slipped spin ends elsewhere).
  std::vector<std::pair<float, Eigen::Index>> by_norm;
  by_norm.reserve(used_);
  for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(used_); ++k) by_norm.emplace_back(diffs_.row(k).squaredNorm(), k);
  std::sort(by_norm.begin(), by_norm.end());
  const auto keep = std::max<std::size_t>(2, static_cast<std::size_t>(std::ceil((1.0 - cfg_.trim) * static_cast<double>(used_))));
  const Eigen::Index D = dims_;
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(D, D);
  for (std::size_t k = 0; k < std::min(keep, by_norm.size()); ++k) {
    const Eigen::VectorXd d = diffs_.row(by_norm[k].second).transpose().cast<double>();
    s.noalias() += d * d.transpose();
  }
  s /= static_cast<double>(std::min(keep, by_norm.size()));
  const double mean_var = s.trace() / static_cast<double>(D);
  if (!(mean_var > 0) || !std::isfinite(mean_var))
    return make_error("the whitening's pairs show no variation (every pair of views identical)");
  s += cfg_.lambda * mean_var * Eigen::MatrixXd::Identity(D, D);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(s);
  if (es.info() != Eigen::Success) return make_error("the whitening's eigen-decomposition failed");
  const Eigen::MatrixXd w =
      std::sqrt(mean_var) * es.eigenvectors() * es.eigenvalues().cwiseInverse().cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
  w_ = w.cast<float>();
  active_ = true;
  return {};
}

Status Whitener::set_matrix(const Eigen::MatrixXf& w) {
  if (w.rows() != dims_ || w.cols() != dims_)
    return make_error(fmt::format("a whitening map of {}x{} for features of {} dims", w.rows(), w.cols(), dims_));
  if (!w.allFinite()) return make_error("the whitening map holds a value that is not finite");
  w_ = w;
  active_ = true;
  return {};
}

void Whitener::apply(const float* x, float* out) const noexcept {
  const Eigen::Map<const Eigen::VectorXf> v(x, dims_);
  Eigen::Map<Eigen::VectorXf> o(out, dims_);
  if (!active_) {
    o = v;
    return;
  }
  o.noalias() = w_ * v;
}

void Whitener::apply_in_place(float* x) noexcept {
  if (!active_) return;
  apply(x, tmp_.data());
  Eigen::Map<Eigen::VectorXf>(x, dims_) = tmp_;
}

}  // namespace engram::clustering
