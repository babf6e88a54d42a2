#include "engram/clustering/touzet_som.hpp"

#include <gtest/gtest.h>

#include "engram/clustering/memory.hpp"

using namespace engram::clustering;

namespace {
// A 3x3 grid with 1-D prototypes 0..8 set by first-inputs initialisation.
std::unique_ptr<TouzetSom> make3x3() {
  TouzetParams p;
  p.grid = Grid{3, 3};
  auto som = std::make_unique<TouzetSom>(1, p);
  for (int i = 0; i < 9; ++i) {
    const float v = static_cast<float>(i) * 10.0f;
    EXPECT_EQ(som->learn(&v).node, static_cast<std::uint32_t>(i));
  }
  return som;
}

}  // namespace

TEST(TouzetSom, FirstInputsInitialise) {
  const auto owner = make3x3();
  TouzetSom& som = *owner;
  EXPECT_EQ(som.node_count(), 9u);
  for (std::uint32_t i = 0; i < 9; ++i) EXPECT_FLOAT_EQ(*som.prototype(i), static_cast<float>(i) * 10.0f);
}

TEST(TouzetSom, HandComputed3x3CentreWinner) {
  const auto owner = make3x3();
  TouzetSom& som = *owner;
  // Prototypes (grid):  0 10 20 / 30 40 50 / 60 70 80.  Input 42: winner is node 4 (40).
  const float x = 42.0f;
  const Match m = som.learn(&x);
  EXPECT_EQ(m.node, 4u);
  EXPECT_FLOAT_EQ(m.distance, 2.0f);
  // Winner: 40 + 0.9 * (42 - 40) = 41.8
  EXPECT_FLOAT_EQ(*som.prototype(4), 41.8f);
  // Four cardinal neighbours: w + 0.4 * (42 - w)
  EXPECT_FLOAT_EQ(*som.prototype(1), 10.0f + 0.4f * 32.0f);  // up
  EXPECT_FLOAT_EQ(*som.prototype(3), 30.0f + 0.4f * 12.0f);  // left
  EXPECT_FLOAT_EQ(*som.prototype(5), 50.0f + 0.4f * -8.0f);  // right
  EXPECT_FLOAT_EQ(*som.prototype(7), 70.0f + 0.4f * -28.0f); // down
  // Corners (the diagonals of the centre) do not move.
  EXPECT_FLOAT_EQ(*som.prototype(0), 0.0f);
  EXPECT_FLOAT_EQ(*som.prototype(2), 20.0f);
  EXPECT_FLOAT_EQ(*som.prototype(6), 60.0f);
  EXPECT_FLOAT_EQ(*som.prototype(8), 80.0f);
}

TEST(TouzetSom, HandComputed3x3CornerWinnerHasTwoNeighbours) {
  const auto owner = make3x3();
  TouzetSom& som = *owner;
  const float x = -5.0f;  // winner node 0 (0)
  EXPECT_EQ(som.learn(&x).node, 0u);
  EXPECT_FLOAT_EQ(*som.prototype(0), 0.0f + 0.9f * -5.0f);
  EXPECT_FLOAT_EQ(*som.prototype(1), 10.0f + 0.4f * -15.0f);
  EXPECT_FLOAT_EQ(*som.prototype(3), 30.0f + 0.4f * -35.0f);
  for (std::uint32_t i : {2u, 4u, 5u, 6u, 7u, 8u}) EXPECT_FLOAT_EQ(*som.prototype(i), static_cast<float>(i) * 10.0f);
}

TEST(TouzetSom, RatesAreConfigurable) {
  TouzetParams p;
  p.grid = Grid{2, 1};
  p.alpha_winner = 0.5f;
  p.alpha_neighbour = 0.25f;
  TouzetSom som(1, p);
  float a = 0, b = 10;
  (void)som.learn(&a);
  (void)som.learn(&b);
  const float x = 2;
  EXPECT_EQ(som.learn(&x).node, 0u);
  EXPECT_FLOAT_EQ(*som.prototype(0), 1.0f);
  EXPECT_FLOAT_EQ(*som.prototype(1), 10.0f + 0.25f * -8.0f);
}

TEST(TouzetSom, RandomInitIsSeeded) {
  TouzetParams p;
  p.grid = Grid{4, 4};
  p.init = SomInit::Random;
  p.seed = 7;
  TouzetSom a(8, p), b(8, p);
  EXPECT_EQ(a.node_count(), 16u);
  for (std::uint32_t i = 0; i < 16; ++i)
    for (int j = 0; j < 8; ++j) {
      EXPECT_EQ(a.prototype(i)[j], b.prototype(i)[j]);
      EXPECT_GE(a.prototype(i)[j], 0.0f);
      EXPECT_LT(a.prototype(i)[j], 1.0f);
    }
}

TEST(Metrics, QuantizationAndTopographicError) {
  const auto owner = make3x3();
  TouzetSom& som = *owner;
  std::vector<float> samples{1.0f, 39.0f, 44.0f};
  EXPECT_NEAR(quantization_error(som, samples, 1), (1.0 + 1.0 + 4.0) / 3.0, 1e-6);
  // 1 -> nodes 0 and 1 (adjacent); 39 -> 4 and 3 (adjacent); 44 -> 4 and 5 (adjacent)
  EXPECT_DOUBLE_EQ(topographic_error(som, samples, 1), 0.0);
  // 25: nearest 20 (node 2) and 30 (node 3): not grid neighbours.
  std::vector<float> bad{25.0f};
  EXPECT_DOUBLE_EQ(topographic_error(som, bad, 1), 1.0);
}
