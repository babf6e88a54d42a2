#include "engram/clustering/kohonen_som.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace engram::clustering;

TEST(KohonenSom, RateAndRadiusDecayThenStay) {
  KohonenParams p;
  p.grid = Grid{4, 4};
  p.alpha_initial = 0.5f;
  p.alpha_final = 0.05f;
  p.sigma_initial = 2.0f;
  p.sigma_final = 0.5f;
  p.decay_steps = 100;
  KohonenSom som(2, p);
  EXPECT_FLOAT_EQ(som.alpha_at(0), 0.5f);
  EXPECT_NEAR(som.alpha_at(50), 0.5 * std::sqrt(0.1), 1e-5);
  EXPECT_FLOAT_EQ(som.alpha_at(100), 0.05f);
  EXPECT_FLOAT_EQ(som.alpha_at(1000), 0.05f);
  EXPECT_FLOAT_EQ(som.sigma_at(100), 0.5f);
}

TEST(KohonenSom, GaussianNeighbourhoodUpdate) {
  KohonenParams p;
  p.grid = Grid{3, 1};
  p.alpha_initial = 0.5f;
  p.alpha_final = 0.5f;
  p.sigma_initial = 1.0f;
  p.sigma_final = 1.0f;
  KohonenSom som(1, p);
  for (float v : {0.0f, 10.0f, 20.0f}) (void)som.learn(&v);
  const float x = 2.0f;  // winner 0
  EXPECT_EQ(som.learn(&x).node, 0u);
  EXPECT_FLOAT_EQ(*som.prototype(0), 0.0f + 0.5f * 2.0f);
  EXPECT_NEAR(*som.prototype(1), 10.0f + 0.5f * std::exp(-0.5f) * -8.0f, 1e-4);
  EXPECT_NEAR(*som.prototype(2), 20.0f + 0.5f * std::exp(-2.0f) * -18.0f, 1e-4);
}
