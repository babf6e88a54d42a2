// The evaluator: deterministic for a seed, every JSON field present, and a
// perfect memory on a tiny world reaches every goal.
#include <gtest/gtest.h>

#include "engram/sim/evaluator.hpp"
#include "engram/version.hpp"

using namespace engram;
using namespace engram::sim;

namespace {
World load(const std::string& name) {
  auto w = load_world(std::string(kSourceDir) + "/config/worlds/" + name + ".yaml");
  EXPECT_TRUE(w) << w.error().message;
  return std::move(w).value();
}
EvalConfig small(clustering::ClustererKind kind) {
  EvalConfig c;
  c.clusterer.kind = kind;
  c.clusterer.nodes = 64;
  c.train_steps = 400;
  c.goals = 5;
  c.seed = 3;
  return c;
}
}  // namespace

TEST(Eval, SeededRunIsDeterministicAndJsonHasEveryField) {
  const World w = load("default");
  for (auto kind : {clustering::ClustererKind::Touzet, clustering::ClustererKind::Bsoc}) {
    auto a = run_eval(w, small(kind));
    auto b = run_eval(w, small(kind));
    ASSERT_TRUE(a) << a.error().message;
    ASSERT_TRUE(b);
    EXPECT_EQ(a->success_rate, b->success_rate);
    EXPECT_EQ(a->goal_node_rate, b->goal_node_rate);
    EXPECT_EQ(a->total_steps, b->total_steps);
    EXPECT_EQ(a->help_requests, b->help_requests);
    EXPECT_EQ(a->quantization_error, b->quantization_error);
    const std::string j = a->json();
    for (const char* field : {"success_rate", "goal_node_rate", "steps_ratio_mean", "steps_ratio_median",
                              "help_requests", "overrides", "quantization_error", "topographic_error",
                              "train_steps_per_second", "steps_per_second"}) {
      EXPECT_NE(j.find(std::string("\"") + field + "\""), std::string::npos) << field;
    }
    EXPECT_GT(a->steps_per_second, 0);
  }
}

TEST(Eval, PerfectMemoryOnATinyWorldReachesEveryGoal) {
  auto w = load_world_text(R"(
map: |
  ######
  #....#
  #.#..#
  ######
start: {x: 1, y: 1}
)", "tiny.yaml", ".");
  ASSERT_TRUE(w) << w.error().message;
  EvalConfig c = small(clustering::ClustererKind::Bsoc);
  c.oracle_memory = true;
  c.train_steps = 3000;
  c.goals = 20;
  auto r = run_eval(*w, c);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_DOUBLE_EQ(r->success_rate, 1.0);
  EXPECT_DOUBLE_EQ(r->steps_ratio_mean, 1.0);  // a learned deterministic world: optimal paths
  EXPECT_EQ(r->help_requests.at("no_path") + r->help_requests.at("over_estimate"), 0u);
}

TEST(Eval, OracleOperatorAnswersHelpWithOverrides) {
  const World w = load("default");
  EvalConfig c = small(clustering::ClustererKind::Kohonen);  // a weak memory: it will ask
  c.oracle = true;
  auto r = run_eval(w, c);
  ASSERT_TRUE(r) << r.error().message;
  std::uint32_t help = 0;
  for (const auto& [k, v] : r->help_requests) help += v;
  EXPECT_GT(help, 0u);
  // One override per help request, but "where am I" (ambiguous), which
  // the oracle answers with the true node instead.
  EXPECT_EQ(r->overrides, help - r->help_requests.at("ambiguous"));
  EXPECT_EQ(r->operator_kind, "oracle");
}
