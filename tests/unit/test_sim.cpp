// Simulator: world files, kinematics, renderer, optimal paths.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engram/sim/optimal_paths.hpp"
#include "engram/sim/renderer.hpp"
#include "engram/version.hpp"

using namespace engram;
using namespace engram::sim;
using planner::Action;

namespace {
// 5 x 4 cells:   #####
//                #..##
//                #...#
//                #####
const char* kTiny = R"(
map: |
  #####
  #..##
  #...#
  #####
textures:
  '#': {pattern: bricks, color: [150, 60, 40], color2: [200, 200, 200], seed: 3, per_cell: true}
start: {x: 1, y: 1, heading: 0}
)";

World tiny() {
  auto w = load_world_text(kTiny, "tiny.yaml", ".");
  EXPECT_TRUE(w) << w.error().message;
  return std::move(w).value();
}

std::string refused(const std::string& yaml) {
  auto w = load_world_text(yaml, "bad.yaml", ::testing::TempDir());
  EXPECT_FALSE(w);
  if (w) return {};
  EXPECT_EQ(w.error().code, 2);
  return w.error().message;
}
}  // namespace

TEST(World, ShippedWorldsLoad) {
  for (const char* name : {"default", "corridors", "photos"}) {
    auto w = load_world(std::string(kSourceDir) + "/config/worlds/" + name + ".yaml");
    ASSERT_TRUE(w) << w.error().message;
    EXPECT_EQ(w->name, name);
    EXPECT_GT(w->free_cells(), 20);
  }
}

TEST(World, HeldOutBenchWorldsLoad) {
  for (const char* name : {"gallery", "maze"}) {
    auto w = load_world(std::string(kSourceDir) + "/tests/bench/worlds/" + name + ".yaml");
    ASSERT_TRUE(w) << w.error().message;
    EXPECT_EQ(w->name, name);
    EXPECT_GT(w->free_cells(), 50);
  }
}

TEST(World, BadFilesAreRefusedWithTheirMessage) {
  EXPECT_NE(refused("map: |\n  ###\n  #.#\n  ###\nstart: {x: 1, y: 1}\ncolour: red\n").find("unknown key 'colour'"),
            std::string::npos);
  EXPECT_NE(refused("map: |\n  ###\n  ###\nstart: {x: 1, y: 1}\n").find("no free cell"), std::string::npos);
  EXPECT_NE(refused("map: |\n  ###\n  #.#\n  ###\ntextures:\n  '#': {image: missing.png}\nstart: {x: 1, y: 1}\n")
                .find("texture file"),
            std::string::npos);
  EXPECT_NE(refused("map: |\n  #####\n  #.#.#\n  #####\nstart: {x: 1, y: 1}\n").find("boxed in"), std::string::npos);
  EXPECT_NE(refused("map: |\n  ####\n  #..#\n  ####\nstart: {x: 0, y: 1}\n").find("inside a wall"), std::string::npos);
  EXPECT_NE(refused("map: |\n  ####\n  #..#\n  ####\nstart: {x: 9, y: 1}\n").find("outside the map"), std::string::npos);
  EXPECT_NE(refused("map: |\n  #X##\n  #..#\n  ####\nstart: {x: 1, y: 1}\n").find("wall id 'X'"), std::string::npos);
  EXPECT_NE(refused("map: |\n  ####\n  ...#\n  ####\nstart: {x: 1, y: 1}\n").find("edge"), std::string::npos);
  EXPECT_NE(refused("map: |\n  ####\n  #..#\n  ####\nstart: {x: 1, y: 1}\n"
                    "textures:\n  '#': {pattern: plaid}\n").find("unknown texture pattern"),
            std::string::npos);
  EXPECT_NE(refused("map: [1, 2\n").find("not valid YAML"), std::string::npos);
}

TEST(Kinematics, BumpingAWallLeavesThePoseUnchanged) {
  World w = tiny();
  Kinematics k(w, {});
  const Pose p{2, 1, 0};  // facing east into the wall at (3, 1)
  const auto r = k.apply(p, Action::Forward);
  EXPECT_TRUE(r.bumped);
  EXPECT_EQ(r.pose, p);
  const auto f = k.apply(Pose{1, 1, 0}, Action::Forward);
  EXPECT_FALSE(f.bumped);
  EXPECT_EQ(f.pose, (Pose{2, 1, 0}));
  // Diagonal south-east from (2,1) would cut the corner of (3,1): refused.
  EXPECT_TRUE(k.apply(Pose{2, 1, 7}, Action::Forward).bumped);
  // Diagonal south-east from (1,1) to (2,2): both sides free, allowed.
  EXPECT_EQ(k.apply(Pose{1, 1, 7}, Action::Forward).pose, (Pose{2, 2, 7}));
  // back is off by default
  EXPECT_EQ(k.apply(Pose{2, 1, 0}, Action::Back).pose, (Pose{2, 1, 0}));
  KinematicsConfig kc;
  kc.allow_back = true;
  Kinematics kb(w, kc);
  EXPECT_EQ(kb.apply(Pose{2, 1, 0}, Action::Back).pose, (Pose{1, 1, 0}));
}

TEST(Kinematics, SpinsWrap) {
  World w = tiny();
  Kinematics k8(w, {});
  EXPECT_EQ(k8.apply(Pose{1, 1, 7}, Action::SpinLeft).pose.heading, 0);
  EXPECT_EQ(k8.apply(Pose{1, 1, 0}, Action::SpinRight).pose.heading, 7);
  KinematicsConfig c4;
  c4.headings = 4;
  Kinematics k4(w, c4);
  EXPECT_EQ(k4.apply(Pose{1, 1, 3}, Action::SpinLeft).pose.heading, 0);
  EXPECT_EQ(k4.apply(Pose{1, 1, 0}, Action::SpinRight).pose.heading, 3);
}

TEST(Kinematics, SlipIsSeededAndReproducible) {
  World w = tiny();
  KinematicsConfig c;
  c.slip = 0.5;
  c.seed = 9;
  Kinematics a(w, c), b(w, c);
  int slipped = 0;
  Pose pa{1, 2, 0}, pb = pa;
  for (int i = 0; i < 200; ++i) {
    const Action act = i % 3 == 0 ? Action::Forward : Action::SpinLeft;
    const auto ra = a.step(pa, act), rb = b.step(pb, act);
    EXPECT_EQ(ra.pose, rb.pose);
    EXPECT_EQ(ra.slipped, rb.slipped);
    slipped += ra.slipped;
    pa = ra.pose;
    pb = rb.pose;
  }
  EXPECT_GT(slipped, 60);
  EXPECT_LT(slipped, 140);
}

TEST(Renderer, DeterministicSizedAndHeadingDependent) {
  World w = tiny();
  RenderConfig rc;
  rc.width = 80;
  rc.height = 60;
  Renderer r(w, 8, rc);
  const cv::Mat a = r.render(Pose{1, 2, 0}).clone();
  EXPECT_EQ(a.cols, 80);
  EXPECT_EQ(a.rows, 60);
  EXPECT_EQ(a.type(), CV_8UC3);
  const cv::Mat b = r.render(Pose{1, 2, 0}).clone();
  EXPECT_EQ(cv::norm(a, b, cv::NORM_L1), 0.0);  // same pose, same image
  const cv::Mat c = r.render(Pose{1, 2, 2}).clone();
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 1000.0);  // another heading, another image
  // Noise is seeded: the same frame number gives the same noisy image.
  rc.noise = 8;
  Renderer n1(w, 8, rc), n2(w, 8, rc);
  EXPECT_EQ(cv::norm(n1.render(Pose{1, 2, 0}, 5), n2.render(Pose{1, 2, 0}, 5), cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(n1.render(Pose{1, 2, 0}, 5).clone(), a, cv::NORM_L1), 0.0);
}

// The renderer shades a texel's three channels in one SIMD step; every byte
// value at every position, under shades that darken, brighten, saturate and
// black out, gives the scalar formula's bytes.
TEST(Renderer, ShadedTexelsAreTheScalarFormulasBytes) {
  auto scalar = [](std::uint8_t c, float shade) {
    const float v = static_cast<float>(c) * shade;
    return static_cast<std::uint8_t>(v < 0 ? 0 : v > 255 ? 255 : v);
  };
  const float shades[] = {0.0f, 1e-3f, 0.1f, 0.3333333f, 0.8f, 0.95f, 1.0f, 1.0000001f, 1.17f, 1.6f, 2.5f, 300.0f};
  int saturated = 0, truncated = 0;
  for (const float shade : shades)
    for (int v = 0; v < 256; ++v) {
      const std::uint8_t tc[3] = {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(255 - v), static_cast<std::uint8_t>((v * 37) % 256)};
      std::uint8_t out[3] = {0, 0, 0};
      engram::sim::shade_texel(tc, shade, out);
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(out[c], scalar(tc[c], shade)) << "channel " << c << " value " << int(tc[c]) << " shade " << shade;
        saturated += out[c] == 255 && tc[c] != 255;
        truncated += static_cast<float>(tc[c]) * shade != static_cast<float>(out[c]);
      }
    }
  EXPECT_GT(saturated, 100);  // the clamp was exercised ...
  EXPECT_GT(truncated, 100);  // ... and so was the truncation
}

TEST(OptimalPaths, HandCheckedLengths) {
  World w = tiny();
  Kinematics k(w, {});
  OptimalPaths op(w, k);
  EXPECT_EQ(op.states().size(), 5u * 8u);
  // Same cell, opposite heading: four spins.
  EXPECT_EQ(op.distance(Pose{1, 1, 0}, Pose{1, 1, 4}), 4);
  // One step forward.
  EXPECT_EQ(op.distance(Pose{1, 1, 0}, Pose{2, 1, 0}), 1);
  // (1,1) facing east to (3,2) facing east: spin right to SE, forward to (2,2), spin left, forward = 4.
  EXPECT_EQ(op.distance(Pose{1, 1, 0}, Pose{3, 2, 0}), 4);
  op.set_goal(Pose{3, 2, 0});
  EXPECT_EQ(op.best_action(Pose{3, 2, 0}), Action::Stop);
  EXPECT_NE(op.best_action(Pose{1, 1, 0}), Action::Stop);
  // The oracle's action always takes a step closer.
  Pose p{1, 1, 4};
  int d = op.distance(p);
  while (d > 0) {
    p = k.apply(p, op.best_action(p)).pose;
    EXPECT_EQ(op.distance(p), d - 1);
    d = op.distance(p);
  }
}
