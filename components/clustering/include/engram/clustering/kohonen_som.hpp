#pragma once
// KohonenSom: the textbook self-organizing map, for comparison. Gaussian
// neighbourhood on the grid, h = exp(-d^2 / (2 sigma^2)); learning rate and
// radius decay exponentially from their initial to their final values over
// decay_steps steps, then stay final.
#include "engram/clustering/touzet_som.hpp"

namespace engram::clustering {

struct KohonenParams {
  Grid grid;
  float alpha_initial = 0.5f;
  float alpha_final = 0.02f;
  float sigma_initial = 0;  // 0 = half the larger grid side
  float sigma_final = 0.5f;
  std::uint64_t decay_steps = 5000;
  SomInit init = SomInit::FirstInputs;
  std::uint64_t seed = 1;
};

class KohonenSom final : public Clusterer {
 public:
  /// Not real-time safe.
  KohonenSom(int dims, const KohonenParams& p);
  /// Real-time safe.
  Match learn(const float* x) noexcept override;
  bool adjacent(std::uint32_t a, std::uint32_t b) const noexcept override { return p_.grid.adjacent4(a, b); }
  bool has_topology() const noexcept override { return true; }
  /// Rate and radius at a given step.
  float alpha_at(std::uint64_t step) const noexcept;
  float sigma_at(std::uint64_t step) const noexcept;

 protected:
  void save_params(persist::BlobWriter& w) const override;
  Status load_params(persist::BlobReader& r) override;

 private:
  KohonenParams p_;
};

}  // namespace engram::clustering
