#pragma once
// TouzetSom: the self-organizing map exactly as Touzet publishes it. Nodes
// on a W x H grid; on each learning step the winner moves with alpha_winner
// (0.9) and its four cardinal neighbours with alpha_neighbour (0.4):
// w += alpha * (x - w). Nothing else moves, and nothing decays.
#include <cstdint>

#include "engram/clustering/clusterer.hpp"

namespace engram::clustering {

enum class SomInit : std::uint8_t { FirstInputs, Random };

struct TouzetParams {
  Grid grid;
  float alpha_winner = 0.9f;
  float alpha_neighbour = 0.4f;
  SomInit init = SomInit::FirstInputs;
  std::uint64_t seed = 1;
};

class TouzetSom final : public Clusterer {
 public:
  /// Not real-time safe.
  TouzetSom(int dims, const TouzetParams& p);
  /// Real-time safe.
  Match learn(const float* x) noexcept override;
  bool adjacent(std::uint32_t a, std::uint32_t b) const noexcept override { return p_.grid.adjacent4(a, b); }
  bool has_topology() const noexcept override { return true; }
  const TouzetParams& params() const { return p_; }

 protected:
  void save_params(persist::BlobWriter& w) const override;
  Status load_params(persist::BlobReader& r) override;

 private:
  TouzetParams p_;
};

/// Fills the first `n` prototypes with seeded uniform values in [0, 1).
void random_init(Prototypes& protos, std::uint32_t n, std::uint64_t seed);
/// Real-time safe. Copies x into node `node` (first-inputs initialisation).
void copy_row(Prototypes& protos, std::uint32_t node, const float* x, int dims) noexcept;

}  // namespace engram::clustering
