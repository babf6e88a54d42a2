// The evaluator: deterministic for a seed, every JSON field present, and a
// perfect memory on a tiny world reaches every goal.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "engram/eval/evaluator.hpp"
#include "engram/eval/node_tally.hpp"
#include "engram/planner/planner_config.hpp"
#include "engram/runtime/config.hpp"
#include "engram/sim/sim_config.hpp"
#include "engram/version.hpp"

using namespace engram;
using namespace engram::sim;

namespace {
World load(const std::string& name) {
  auto w = load_world(std::string(kSourceDir) + "/config/worlds/" + name + ".yaml");
  EXPECT_TRUE(w) << w.error().message;
  return std::move(w).value();
}
// A 2x4 room with one pillar: small enough to learn fully, aliased enough
// that some views name another state.
Result<World> tiny_world() {
  return load_world_text(R"(
map: |
  ######
  #....#
  #.#..#
  ######
start: {x: 1, y: 1}
)", "tiny.yaml", ".");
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
// The shipped memory (BSOC, 1024 nodes, Ward's merge) on `steps` training steps.
EvalConfig shipped_memory(std::uint32_t steps, std::uint32_t goals) {
  EvalConfig c = small(clustering::ClustererKind::Bsoc);
  c.clusterer.nodes = 1024;
  c.clusterer.bsoc_merge = clustering::BsocMerge::Ward;
  c.train_steps = steps;
  c.goals = goals;
  return c;
}
// The shipped realistic defaults' perception (sim.profile=realistic, as the
// schema's defaults set it): noise, drift, slip and a body that never rests
// at the same spot. The image size stays the test's.
void realistic_perception(EvalConfig& c) {
  ConfigSchema schema;
  add_sim_schema(schema);
  auto defaults = load_config_text(schema, "", "realistic defaults", {});
  ASSERT_TRUE(defaults.ok()) << defaults.error().message;
  const RenderConfig r = render_config_from(*defaults);
  const KinematicsConfig k = kinematics_config_from(*defaults);
  c.render.noise = r.noise;
  c.render.drift = r.drift;
  c.kinematics.slip = k.slip;
  c.kinematics.position_jitter = k.position_jitter;
  c.kinematics.heading_jitter_deg = k.heading_jitter_deg;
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
                              "train_steps_per_second", "steps_per_second", "goal_recognition", "percept_accuracy",
                              "belief_accuracy", "success_recognised", "success_unrecognised", "unrecognised_goals",
                              "coverage"}) {
      EXPECT_NE(j.find(std::string("\"") + field + "\""), std::string::npos) << field;
    }
    EXPECT_GT(a->total_steps, 0u);
    EXPECT_TRUE(std::isfinite(a->steps_per_second) && a->steps_per_second > 0) << a->steps_per_second;
    EXPECT_GT(a->coverage, 0.0);
    EXPECT_LE(a->coverage, 1.0);
    EXPECT_EQ(a->coverage, b->coverage);
  }
  // Coverage is the share of states visited: a run that trains for a
  // single step has seen a handful of the default world's 400-odd states.
  EvalConfig one = small(clustering::ClustererKind::Bsoc);
  one.train_steps = 1;
  auto brief = run_eval(w, one);
  ASSERT_TRUE(brief);
  EXPECT_LT(brief->coverage, 0.02);
  EXPECT_GT(brief->coverage, 0.0);
}

// The loss figures: with exact repeats on the default world every node
// learned views of one state only (the merges of duplicates followed, ids
// moving), so every goal is recognised and every percept is right; with
// noise and fewer nodes than states they are fractions; the oracle memory
// has none.
TEST(Eval, LossFiguresFollowTheMemorysNodes) {
  const World w = load("default");
  EvalConfig c = shipped_memory(5000, 10);
  auto exact = run_eval(w, c);
  ASSERT_TRUE(exact) << exact.error().message;
  EXPECT_DOUBLE_EQ(exact->goal_recognition, 1.0);
  EXPECT_DOUBLE_EQ(exact->percept_accuracy, 1.0);
  EXPECT_DOUBLE_EQ(exact->belief_accuracy, 1.0);
  // Every goal recognised: its success is the run's, and there are no others.
  EXPECT_DOUBLE_EQ(exact->success_recognised, exact->success_rate);
  EXPECT_TRUE(std::isnan(exact->success_unrecognised));
  EXPECT_EQ(exact->unrecognised_no_node, 0u);
  c.render.noise = 8;
  c.kinematics.position_jitter = 0.2;
  c.kinematics.heading_jitter_deg = 5;
  c.clusterer.nodes = 256;  // fewer nodes than the 416 states: some stand for two
  c.train_steps = 2000;
  auto noisy = run_eval(w, c);
  ASSERT_TRUE(noisy);
  for (double v : {noisy->goal_recognition, noisy->percept_accuracy, noisy->belief_accuracy}) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
  }
  EXPECT_LT(noisy->percept_accuracy, 1.0);
  c.oracle_memory = true;
  auto oracle = run_eval(w, c);
  ASSERT_TRUE(oracle);
  EXPECT_TRUE(std::isnan(oracle->goal_recognition));
  EXPECT_TRUE(std::isnan(oracle->success_recognised));
  EXPECT_TRUE(std::isnan(oracle->success_unrecognised));
}

// Goals reached, split by whether the goal image's node stands for the
// goal's state: under realistic perception some goal images are taken for
// another place, and the two shares, each weighed by the goals it covers,
// add up to the run's success.
TEST(Eval, SuccessSplitsByWhetherTheGoalImageWasRecognised) {
  const World w = load("default");
  EvalConfig c = shipped_memory(5000, 30);
  realistic_perception(c);
  c.whiten.pairs = 250;
  auto r = run_eval(w, c);
  ASSERT_TRUE(r) << r.error().message;
  const double recognised = r->goal_recognition * c.goals;
  ASSERT_GT(recognised, 0.0);
  ASSERT_LT(recognised, static_cast<double>(c.goals)) << "every goal image recognised: the split is not exercised";
  for (double v : {r->success_recognised, r->success_unrecognised}) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
  }
  EXPECT_NEAR(r->success_recognised * recognised + r->success_unrecognised * (c.goals - recognised), r->success_rate * c.goals,
              1e-9);
  // Why a goal image was not recognised: a place never seen has no node either.
  EXPECT_LE(r->unrecognised_no_node, c.goals - static_cast<std::uint32_t>(std::lround(recognised)));
  EXPECT_LE(r->unrecognised_never_seen, r->unrecognised_no_node);
}

TEST(Eval, PerfectMemoryOnATinyWorldReachesEveryGoal) {
  auto w = tiny_world();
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

// The diagnostics that split the labelled memory's losses: a chain learned
// from the true states and a goal taken for its true state. The tiny world's
// views repeat exactly but are aliased (a quarter of the percepts name
// another state): the chain learned from them leaves the belief about as
// wrong as the percept, the true chain lets it tell the places apart. They
// refuse a run they cannot mean anything in.
TEST(Eval, TrueChainAndTrueGoalDiagnostics) {
  auto w = tiny_world();
  ASSERT_TRUE(w) << w.error().message;
  EvalConfig c = small(clustering::ClustererKind::Bsoc);
  c.labelled_memory = true;
  c.true_chain = true;
  c.true_goal = true;
  c.train_steps = 3000;
  c.goals = 20;
  auto refused = run_eval(*w, c);  // learning in episodes would undo the true chain
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, 2);
  EXPECT_NE(refused.error().message.find("learn_in_episodes=false"), std::string::npos) << refused.error().message;
  c.learn_in_episodes = false;
  // The chain learned from the percepts alone, without the ways back its
  // spins imply (chain.inverse_spins): on this small look-alike world those
  // alone make it as good as the true one.
  c.decision.inverse_spins = false;
  auto r = run_eval(*w, c);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->clusterer, "labelled");
  EXPECT_DOUBLE_EQ(r->goal_recognition, 1.0);
  EXPECT_LT(r->percept_accuracy, 0.9);
  c.true_chain = false;
  auto learned = run_eval(*w, c);
  ASSERT_TRUE(learned) << learned.error().message;
  EXPECT_DOUBLE_EQ(learned->goal_recognition, 1.0);
  EXPECT_GT(r->belief_accuracy, learned->belief_accuracy + 0.2);
  EXPECT_GT(r->success_rate, learned->success_rate + 0.3);
  c.labelled_memory = false;
  auto no_labels = run_eval(*w, c);
  ASSERT_FALSE(no_labels);
  EXPECT_NE(no_labels.error().message.find("labelled_memory"), std::string::npos) << no_labels.error().message;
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

// The tally follows the memory's merges: the kept node takes the removed
// one's views, and the node that moved into the removed id keeps its own.
TEST(Eval, NodeTallyFollowsMerges) {
  NodeTally t;
  t.seen.resize(4);
  t.learned(0, 10);
  t.learned(1, 11);
  t.learned(1, 11);
  t.learned(2, 12);
  t.learned(3, 13);
  t.learned(3, 13);
  t.learned(3, 13);
  EXPECT_EQ(t.state_of(1), 11);
  t.on_merge(0, 1, 3);  // 1 joins 0; node 3 takes id 1
  EXPECT_EQ(t.state_of(0), 11) << "two views of 11 against one of 10";
  EXPECT_EQ(t.state_of(1), 13) << "the moved node keeps its views";
  EXPECT_EQ(t.state_of(3), -1) << "the old id is free";
  EXPECT_EQ(t.state_of(2), 12);
  t.on_merge(2, 0, 0);  // no node moved
  EXPECT_EQ(t.state_of(2), 11);
  EXPECT_EQ(t.state_of(0), -1);
  EXPECT_EQ(t.state_of(99), -1);
}

// A goal's place: its views over all nodes, and the nodes that stand for it.
TEST(Eval, NodeTallyCountsAPlacesViewsAndItsOwnNodes) {
  NodeTally t;
  t.seen.resize(3);
  t.learned(0, 10);
  t.learned(0, 10);
  t.learned(0, 11);  // a view of 11 in 10's node
  t.learned(1, 11);
  t.learned(1, 12);
  t.learned(1, 12);
  t.learned(2, 12);
  EXPECT_EQ(t.count_of(10).views, 2u);
  EXPECT_EQ(t.count_of(10).nodes, 1u);
  EXPECT_EQ(t.count_of(11).views, 2u);
  EXPECT_EQ(t.count_of(11).nodes, 0u) << "seen twice, but no node stands mostly for it";
  EXPECT_EQ(t.count_of(12).views, 3u);
  EXPECT_EQ(t.count_of(12).nodes, 2u);
  EXPECT_EQ(t.count_of(13).views, 0u) << "never seen";
  EXPECT_EQ(t.count_of(13).nodes, 0u);
}

// The features' whitening in the evaluator: with exact repeats its pairs do
// not differ, so no map is made and the run is the run without it; with
// jittered views the map is made once its pairs are seen (about one step in
// five ends a spin away and back), and the run then differs.
TEST(Eval, WhiteningIsInertOnExactRepeatsAndLearnedFromJitteredViews) {
  const World w = load("default");
  EvalConfig c = shipped_memory(1500, 5);
  auto plain = run_eval(w, c);
  c.whiten.pairs = 100;
  auto same = run_eval(w, c);
  ASSERT_TRUE(plain && same);
  EXPECT_EQ(same->whitened_at, 0u);
  EXPECT_EQ(same->total_steps, plain->total_steps);
  EXPECT_DOUBLE_EQ(same->quantization_error, plain->quantization_error);
  realistic_perception(c);
  auto mapped = run_eval(w, c);
  c.whiten.pairs = 0;
  auto unmapped = run_eval(w, c);
  ASSERT_TRUE(mapped && unmapped);
  EXPECT_EQ(unmapped->whitened_at, 0u);
  EXPECT_GT(mapped->whitened_at, 100u);  // at least two steps per pair
  EXPECT_LT(mapped->whitened_at, 1500u);
  EXPECT_NE(mapped->quantization_error, unmapped->quantization_error);
}

// The evaluator's perception is engram-clustering's MemoryService, which
// goes on collecting spin pairs while seeking, as the component does: a
// whitening that needs more views than the training gives completes during
// the goals, and is reported there.
TEST(Eval, TheWhiteningGoesOnLearningDuringTheGoalsAsTheClusteringDoes) {
  const World w = load("default");
  EvalConfig c = shipped_memory(200, 80);
  c.render.noise = 4;
  c.kinematics.position_jitter = 0.1;
  c.kinematics.heading_jitter_deg = 3;
  c.whiten.pairs = 45;  // 200 exploring steps see about 38
  auto r = run_eval(w, c);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_GT(r->whitened_at, 200u);
  EXPECT_LT(r->whitened_at, r->total_steps);
  // A shorter whitening completes during the training, as before.
  c.whiten.pairs = 10;
  auto early = run_eval(w, c);
  ASSERT_TRUE(early) << early.error().message;
  EXPECT_GT(early->whitened_at, 20u);
  EXPECT_LE(early->whitened_at, 200u);
}

// The evaluator's wiring: the map is told the motion the wheels measured,
// never the simulator's true pose. The same run with wheels that measure
// badly (a turn off by 15 degrees on average, distances by 30%) must map
// worse; were the true pose leaking to the map, it would not care.
TEST(Eval, TheMapKnowsOnlyWhatTheWheelsMeasured) {
  const World w = load("default");
  EvalConfig c = shipped_memory(3000, 5);
  c.decision.map.kind = map::MapKind::Experience;
  c.decision.map.view_led = false;  // the poses alone: what path integration says is all they have
  c.kinematics.distance_noise = 0;
  c.kinematics.turn_noise_deg = 0;
  auto exact = run_eval(w, c);
  ASSERT_TRUE(exact) << exact.error().message;
  c.kinematics.distance_noise = 0.3;
  c.kinematics.turn_noise_deg = 15;
  auto bad = run_eval(w, c);
  ASSERT_TRUE(bad) << bad.error().message;
  EXPECT_GT(bad->experiences_per_place, exact->experiences_per_place + 0.2)
      << "exact wheels " << exact->experiences_per_place << ", bad wheels " << bad->experiences_per_place;
  EXPECT_LT(bad->localisation_accuracy, exact->localisation_accuracy);
}

TEST(Eval, WithExactViewsAndOdometryTheExperienceMapKeepsOneExperiencePerPlace) {
  // No noise, drift, slip or jitter (the test config's): every view of a
  // state repeats exactly and the wheels measure exactly what the body did.
  // The map must then hold each place about once, hardly ever share one
  // experience between places (at this test's small image a few states show
  // the same view: place_purity < 1), mostly know where the robot is (after
  // each goal's teleport it must find out again), and reach the goals.
  const World w = load("default");
  EvalConfig c = shipped_memory(4000, 20);
  c.kinematics.distance_noise = 0;
  c.kinematics.turn_noise_deg = 0;
  c.decision.map.kind = map::MapKind::Experience;
  // The global poses alone: with exact wheels they hold, and this test's
  // small image shows several states exactly alike, which the view-led
  // proposals would join (docs/experience-map.md).
  c.decision.map.view_led = false;
  auto r = run_eval(w, c);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->map_kind, "experience");
  EXPECT_GT(r->experiences, 100u);
  EXPECT_LE(r->experiences_per_place, 1.1);
  EXPECT_LE(r->shared_experiences, 0.05);
  EXPECT_GE(r->localisation_accuracy, 0.9);
  EXPECT_EQ(r->map_full, 0u);
  EXPECT_GE(r->success_rate, 0.7);
  EXPECT_NE(r->json().find("\"localisation_accuracy\": 0.9"), std::string::npos) << r->json();
  // Without the map the same run reports no map figures.
  c.decision.map.kind = map::MapKind::None;
  auto none = run_eval(w, c);
  ASSERT_TRUE(none);
  EXPECT_EQ(none->map_kind, "none");
  EXPECT_TRUE(std::isnan(none->localisation_accuracy));
}

// A memory taught once (issue: a map taught once): a run saves its memory
// and chain; another run from a random start and another seed, with no
// exploring at all, uses them. It reaches goals an untaught robot cannot,
// and a damaged file is refused, naming it, with nothing changed.
TEST(Eval, AMemorySavedByOneRunTeachesAnotherThatNeverExplores) {
  const World w = load("default");
  const std::string dir = ::testing::TempDir() + "engram_taught_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  EvalConfig teacher = shipped_memory(3000, 10);
  teacher.save_memory = dir;
  auto t = run_eval(w, teacher);
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_TRUE(std::filesystem::exists(dir + "/memory.mem"));
  ASSERT_TRUE(std::filesystem::exists(dir + "/chain.mem"));

  EvalConfig pupil = shipped_memory(0, 10);
  pupil.seed = 11;
  pupil.memory_from = dir;
  auto taught = run_eval(w, pupil);
  ASSERT_TRUE(taught) << taught.error().message;
  EvalConfig alone = pupil;
  alone.memory_from.clear();
  auto untaught = run_eval(w, alone);
  ASSERT_TRUE(untaught) << untaught.error().message;
  EXPECT_GT(taught.value().success_rate, untaught.value().success_rate + 0.2)
      << "taught " << taught.value().success_rate << ", untaught " << untaught.value().success_rate;
  EXPECT_GT(taught.value().nodes_used, 100u);
  // Lost from a random start (no start pose, no belief): the pupil's belief
  // comes right in most episodes, within the issue's 30 steps at p95.
  ASSERT_TRUE(std::isfinite(taught.value().lost_steps_p95));
  EXPECT_LT(taught.value().never_localised, pupil.goals / 2) << taught.value().json();
  EXPECT_LE(taught.value().lost_steps_p95, 30.0) << taught.value().json();

  // A flipped byte in the chain: refused, naming the file, and the file is left as it was.
  const std::string chain = dir + "/chain.mem";
  std::string bytes;
  {
    std::ifstream in(chain, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_GT(bytes.size(), 100u);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x5a);
  { std::ofstream(chain, std::ios::binary) << bytes; }
  auto broken = run_eval(w, pupil);
  ASSERT_FALSE(broken);
  EXPECT_EQ(broken.error().code, 2);
  EXPECT_NE(broken.error().message.find("chain.mem"), std::string::npos) << broken.error().message;
  std::string after;
  {
    std::ifstream in(chain, std::ios::binary);
    after.assign(std::istreambuf_iterator<char>(in), {});
  }
  EXPECT_EQ(after, bytes);
  std::filesystem::remove_all(dir);
}

// policy.explore=grid: exploring goes to the nearest place and heading that
// the measured motion has not been to. With exact odometry it covers the
// default world in 1000 steps, where novelty exploring (the default) covers
// little more than half, even with a memory too coarse (64 nodes for 416
// states) to tell neighbours apart.
TEST(Eval, ExploringByTheMotionGridCoversTheWorldWithExactOdometry) {
  const World w = load("default");
  EvalConfig c = small(clustering::ClustererKind::Bsoc);
  c.train_steps = 1000;
  c.goals = 0;
  auto novelty = run_eval(w, c);
  c.policy.explore = planner::ExploreRule::Grid;
  auto grid = run_eval(w, c);
  ASSERT_TRUE(novelty && grid);
  EXPECT_GE(grid->coverage, 0.95);
  EXPECT_GT(grid->coverage, novelty->coverage + 0.2);
}

// With the wheels' slips (the realistic defaults), dead reckoning loses
// the grid's pose for good; placed by the lattice's filter (map.grid_lattice),
// which the views correct, exploring covers more of the world.
TEST(Eval, ExploringByTheGridPlacedByTheLatticeCoversMoreDespiteSlips) {
  const World w = load("default");
  double dead = 0, placed = 0;
  const std::uint64_t seeds[] = {1, 2, 3, 4};
  for (std::uint64_t seed : seeds) {
    EvalConfig c = shipped_memory(2000, 0);
    realistic_perception(c);
    c.seed = seed;
    ASSERT_GT(c.kinematics.slip, 0.0);
    c.policy.explore = planner::ExploreRule::Grid;
    auto a = run_eval(w, c);
    c.decision.grid_lattice = true;
    c.decision.map.hypotheses = 64;
    auto b = run_eval(w, c);
    ASSERT_TRUE(a && b);
    std::fprintf(stderr, "seed %d coverage: dead reckoned %.3f, placed by the lattice %.3f\n", static_cast<int>(seed), a->coverage, b->coverage);
    dead += a->coverage / 4;
    placed += b->coverage / 4;
  }
  // Measured: 0.82 dead reckoned, 0.94 placed (seeds 1-4).
  EXPECT_GT(placed, dead + 0.06);
  EXPECT_GT(placed, 0.88);
}

// A goal picture of a place never seen (memory.goal_match_max): the robot
// searches for it, its memory says when a view is the place, and it counts
// as reached only then (driving through it unknowing does not count).
TEST(Eval, GoalsNeverSeenAreSearchedForAndFoundByTheirView) {
  const World w = load("default");
  EvalConfig c = shipped_memory(150, 20);  // exact views; 150 steps see a fraction of the world
  c.goal_match_max = 1e-3f;
  c.policy.explore = planner::ExploreRule::Grid;
  c.decision.search_steps = 1500;
  auto r = run_eval(w, c);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_GT(r->unseen_goals, 0u);
  EXPECT_GT(r->unseen_found, 0u);
  EXPECT_GT(r->unseen_reached, 0u);
  EXPECT_LE(r->unseen_found, r->unseen_goals);
  EXPECT_LE(r->unseen_reached, r->unseen_found);
  const auto it = r->episode_ends.find("reached_unseen");
  ASSERT_NE(it, r->episode_ends.end());
  EXPECT_EQ(it->second, r->unseen_reached);
  EXPECT_NE(r->json().find("\"unseen_goals\": {\"goals\": "), std::string::npos);
  // Without the limit every picture names its nearest node: nothing is unseen.
  c.goal_match_max = 0;
  auto plain = run_eval(w, c);
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->unseen_goals, 0u);
}
