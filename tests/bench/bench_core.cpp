// Cognitive core benchmarks: clusterer learn/classify, Dijkstra, and the
// constant-time check (per-step cost early and late in a run).
#include <array>
#include <random>
#include <span>

#include "engram/sim/optimal_paths.hpp"

#include "bench_common.hpp"
#include "engram/clustering/memory.hpp"
#include "engram/planner/decision_cycle.hpp"
#include "engram/planner/planner.hpp"
#include "engram/planner/planner_config.hpp"
#include "engram/runtime/clock.hpp"
#include "engram/sim/renderer.hpp"
#include "engram/version.hpp"

namespace engram::bench {
namespace {

using clustering::ClustererConfig;
using clustering::ClustererKind;

std::unique_ptr<clustering::Clusterer> make(const std::string& kind, std::uint32_t nodes, int dims,
                                            clustering::BsocMerge merge = clustering::BsocMerge::Distance) {
  ClustererConfig cfg;
  cfg.bsoc_merge = merge;
  if (!clustering::parse_clusterer_kind(kind, cfg.kind)) {
    fmt::print(stderr, "engram-bench: --clusterer must be touzet, kohonen or bsoc\n");
    std::exit(2);
  }
  cfg.nodes = nodes;
  cfg.init = clustering::SomInit::Random;
  auto c = clustering::make_clusterer(cfg, dims);
  if (!c) {
    fmt::print(stderr, "engram-bench: {}\n", c.error().message);
    std::exit(2);
  }
  return std::move(c).value();
}

// A random chain: every node has every action, each with 1..4 successors.
void random_chain(planner::MarkovChain& c, std::mt19937_64& rng) {
  std::uniform_int_distribution<std::uint32_t> node(0, c.nodes() - 1), succ(1, 4), reps(1, 5);
  for (std::uint32_t i = 0; i < c.nodes(); ++i)
    for (std::uint32_t a = 0; a < c.actions(); ++a) {
      const std::uint32_t k = succ(rng);
      for (std::uint32_t s = 0; s < k; ++s) {
        const std::uint32_t j = node(rng), r = reps(rng);
        for (std::uint32_t t = 0; t < r; ++t) c.record(i, a, j);
      }
    }
}

}  // namespace

int bench_som(const Args& a) {
  apply_fifo(a);
  const std::string kind = a.str("clusterer", "touzet");
  const auto nodes = static_cast<std::uint32_t>(a.num("nodes", 64));
  const int dims = static_cast<int>(a.num("dims", 3072));
  const long long updates = a.num("updates", 20000);
  auto c = make(kind, nodes, dims);
  std::mt19937_64 rng(static_cast<std::uint64_t>(a.num("seed", 1)));
  std::uniform_real_distribution<float> u(0, 1);
  // A pool of inputs generated up front so that generation is not timed.
  const std::size_t pool = 512;
  std::vector<float> data(pool * static_cast<std::size_t>(dims));
  for (auto& v : data) v = u(rng);
  // BSOC starts empty: fill it to its bound first so that every timed step merges.
  if (kind == "bsoc")
    for (std::uint32_t i = 0; i <= nodes; ++i) (void)c->learn(&data[(i % pool) * static_cast<std::size_t>(dims)]);
  std::vector<double> learn_us, classify_us;
  learn_us.reserve(static_cast<std::size_t>(updates));
  classify_us.reserve(static_cast<std::size_t>(updates));
  for (long long i = 0; i < updates; ++i) {
    const float* x = &data[(static_cast<std::size_t>(i) % pool) * static_cast<std::size_t>(dims)];
    const auto t0 = rt::monotonic_ns();
    (void)c->learn(x);
    const auto t1 = rt::monotonic_ns();
    (void)c->classify(x);
    const auto t2 = rt::monotonic_ns();
    learn_us.push_back(static_cast<double>(t1 - t0) / 1e3);
    classify_us.push_back(static_cast<double>(t2 - t1) / 1e3);
  }
  // Time to stream the prototype matrix once (a sum over it), for comparison.
  std::vector<double> stream_us;
  volatile float sink = 0;
  for (int r = 0; r < 200; ++r) {
    const auto t0 = rt::monotonic_ns();
    float s = 0;
    for (std::uint32_t n = 0; n < c->node_count(); ++n)
      s += clustering::ConstVecMap(c->prototype(n), dims).sum();
    sink = sink + s;
    stream_us.push_back(static_cast<double>(rt::monotonic_ns() - t0) / 1e3);
  }
  std::vector<float> sample(data.begin(), data.begin() + static_cast<std::ptrdiff_t>(256 * static_cast<std::size_t>(dims)));
  const Summary l = summarize(learn_us), k = summarize(classify_us), s = summarize(stream_us);
  Json()
      .str("bench", "som")
      .str("clusterer", kind)
      .integer("nodes", nodes)
      .integer("dims", dims)
      .integer("updates", updates)
      .num("learn_us_p50", l.p50)
      .num("learn_us_p99", l.p99)
      .num("classify_us_p50", k.p50)
      .num("classify_us_p99", k.p99)
      .num("stream_prototypes_us_p50", s.p50)
      .num("quantization_error", clustering::quantization_error(*c, sample, dims))
      .integer("fifo", a.num("fifo", 0))
      .print();
  return 0;
}

int bench_plan(const Args& a) {
  apply_fifo(a);
  planner::ChainConfig cfg;
  cfg.nodes = static_cast<std::uint32_t>(a.num("nodes", 1024));
  cfg.actions = static_cast<std::uint32_t>(a.num("actions", 8));
  cfg.max_successors = 4;
  if (cfg.nodes < 2 || cfg.actions < 1 || cfg.actions > 64) {
    fmt::print(stderr, "engram-bench: --nodes >= 2 and --actions in [1, 64]\n");
    return 2;
  }
  planner::MarkovChain chain(cfg);
  std::mt19937_64 rng(static_cast<std::uint64_t>(a.num("seed", 1)));
  random_chain(chain, rng);
  planner::Planner p(cfg);
  const long long count = a.num("count", 5000);
  std::uniform_int_distribution<std::uint32_t> node(0, cfg.nodes - 1);
  std::vector<double> us, steady;
  long long found = 0, length = 0;
  const std::string rule = a.str("rule", "path");
  if (rule != "path" && rule != "value") {
    fmt::print(stderr, "engram-bench: --rule must be path or value\n");
    return 2;
  }
  // value: the planner as a decision cycle runs it, a goal kept for
  // --per-goal decisions (from a random node each), each decision up to
  // --sweeps value-iteration sweeps and the plan. "steady" leaves out the
  // first decision after each new goal.
  planner::ValuePlanner v(cfg);
  const long long per_goal = std::max(1LL, a.num("per-goal", 50));
  const auto sweeps = static_cast<std::uint32_t>(a.num("sweeps", 8));
  // --learn N: N random transitions recorded before each plan, as a
  // learning robot does between decisions; the timed plan then includes
  // rebuilding the in-edge index whenever the edge set changed.
  const long long learn = std::max(0LL, a.num("learn", 0));
  std::uniform_int_distribution<std::uint32_t> act(0, cfg.actions - 1);
  std::uint32_t goal = 0;
  for (long long i = 0; i < count; ++i) {
    for (long long l = 0; l < learn; ++l) chain.record(node(rng), act(rng), node(rng));
    const std::uint32_t from = node(rng), to = node(rng);
    const auto t0 = rt::monotonic_ns();
    const planner::Plan* plan;
    if (rule == "path") {
      plan = &p.plan(chain, from, to);
    } else {
      if (i % per_goal == 0) {
        goal = to;
        v.set_goals(std::span<const std::uint32_t>(&goal, 1));
      }
      (void)v.update(chain, sweeps);
      plan = &v.plan(chain, from);
    }
    const double t = static_cast<double>(rt::monotonic_ns() - t0) / 1e3;
    us.push_back(t);
    if (rule == "value" && i % per_goal != 0) steady.push_back(t);
    found += plan->found;
    length += plan->length;
  }
  const Summary s = summarize(us);
  const Summary st = summarize(steady.empty() ? us : steady);
  Json()
      .str("bench", "plan")
      .str("rule", rule)
      .num("steady_p50_us", st.p50)
      .num("steady_p99_us", st.p99)
      .integer("nodes", cfg.nodes)
      .integer("actions", cfg.actions)
      .integer("plans", count)
      .integer("learn", learn)
      .integer("index_builds", static_cast<long long>(p.index_builds()))
      .num("found_fraction", static_cast<double>(found) / static_cast<double>(count))
      .num("mean_length", found ? static_cast<double>(length) / static_cast<double>(found) : 0.0)
      .num("p50_us", s.p50)
      .num("p99_us", s.p99)
      .num("max_us", s.max)
      .integer("fifo", a.num("fifo", 0))
      .print();
  return 0;
}

// The whole decision cycle as engram-eval and engram-planner run it, on
// realistic frames of the default world (noise, drift, jitter; rendered
// outside the timed part, as the camera does): features, learn, belief and
// plan. The robot explores for its first 1 000 steps, then seeks a goal that
// changes every 50 steps, so every step plans. The shipped memory by default
// (HOG 4x3 with chroma, BSOC with Ward's merge, value planning); --features
// pixels --plan path gives the first wave's. Not real-time safe to build.
class ShippedCycle {
 public:
  static std::unique_ptr<ShippedCycle> create(const Args& a, std::uint32_t default_nodes) {
    auto world = sim::load_world(a.str("world", std::string(kSourceDir) + "/config/worlds/default.yaml"));
    if (!world) {
      fmt::print(stderr, "engram-bench: {}\n", world.error().message);
      return nullptr;
    }
    // The shipped features (the schema's defaults, as engram-clustering and
    // engram-eval take them), or the thumbnail with --features pixels.
    ConfigSchema schema;
    clustering::add_capacity_schema(schema);
    clustering::add_memory_schema(schema);
    auto defaults = load_config_text(schema, "{}", "defaults", {});
    if (!defaults) {
      fmt::print(stderr, "engram-bench: {}\n", defaults.error().message);
      return nullptr;
    }
    clustering::FeatureConfig fc = clustering::feature_config_from(defaults.value());
    if (a.str("features", "hog") != "hog") fc = clustering::FeatureConfig{};
    return std::unique_ptr<ShippedCycle>(
        new ShippedCycle(a, std::move(world).value(), fc, static_cast<std::uint32_t>(a.num("nodes", default_nodes))));
  }

  /// One step (the frame rendered untimed); its features-to-decision time in
  /// µs. `timed`: its parts are kept for part_p50() (window(), not run()).
  double step(long long i, bool timed) {
    const cv::Mat& img = renderer_.render(pose_, static_cast<std::uint64_t>(i));
    const auto t0 = rt::monotonic_ns();
    planner::PerceptInput p;
    p.frame_seq = static_cast<std::uint64_t>(i) + 1;
    p.frame_stamp_ns = now_;
    (void)fx_.extract(img, x_.data());
    const auto t1 = rt::monotonic_ns();
    p.node = memory_->learn(x_.data()).node;
    p.match_count = static_cast<std::uint32_t>(memory_->last_matches(std::span(p.matches.data(), planner::kMaxMatches)));
    const auto t2 = rt::monotonic_ns();
    planner::CycleInput in;
    in.now_ns = now_;
    in.percept = &p;
    in.percept_fresh = true;
    in.actuator = &act_;
    const planner::CycleOutput& out = cycle_.step(in);
    const auto t3 = rt::monotonic_ns();
    const double us = static_cast<double>(t3 - t0) / 1e3;
    if (timed) {
      part_us_[0].push_back(static_cast<double>(t1 - t0) / 1e3);
      part_us_[1].push_back(static_cast<double>(t2 - t1) / 1e3);
      part_us_[2].push_back(static_cast<double>(t3 - t2) / 1e3);
    }
    now_ += 10'000'000;
    if (i == 1000) cycle_.set_mode(planner::Mode::Seek, true);
    if (i >= 1000 && i % 50 == 0)
      cycle_.set_goal(static_cast<std::uint32_t>(
          rng_() % std::max<std::uint32_t>(1, cycle_.uses_map() ? cycle_.experience_map().size() : memory_->node_count())));
    if (out.decided && out.decision.action != planner::Action::Stop) {
      const sim::Pose from = pose_;
      const sim::StepResult moved = kin_.step(pose_, out.decision.action);
      pose_ = moved.pose;
      act_ = planner::ActuatorInput{out.decision_seq, true, now_ - 5'000'000};
      act_.has_odometry = true;  // what the wheels measured (the map's input)
      act_.odometry = kin_.odometry(from, out.decision.action, moved);
    } else if (out.decided && out.decision.help != planner::HelpReason::None) {
      cycle_.set_mode(planner::Mode::Explore, true);  // no operator here: wander on, seek again at the next goal
      cycle_.set_mode(planner::Mode::Seek, true);
    }
    return us;
  }
  /// Steps [from, to), timed.
  std::vector<double> window(long long from, long long to) {
    std::vector<double> us;
    us.reserve(static_cast<std::size_t>(to - from));
    for (long long i = from; i < to; ++i) us.push_back(step(i, true));
    return us;
  }
  void run(long long from, long long to) {
    for (long long i = from; i < to; ++i) (void)step(i, false);
  }
  /// The p50 of each part over every timed window:
  /// features, memory (learn and matches), decision cycle (belief, plan).
  std::array<double, 3> part_p50() const {
    std::array<double, 3> p{};
    for (std::size_t k = 0; k < 3; ++k) p[k] = summarize(part_us_[k]).p50;
    return p;
  }

  std::uint32_t nodes() const { return nodes_; }
  int dims() const { return fx_.dims(); }
  std::string features() const { return fx_.tag(); }
  const planner::DecisionCycle& cycle() const { return cycle_; }
  std::uint32_t node_count() const { return memory_->node_count(); }
  /// Value sweeps made so far, and the mean number of outcomes of a tried
  /// (node, action) row: what a sweep's cost grows with.
  std::uint64_t sweeps() const { return cycle_.policy().values().sweeps(); }
  std::uint64_t sweep_work() const { return cycle_.policy().values().work(); }
  double mean_row_outcomes() const {
    const planner::MarkovChain& c = cycle_.chain();
    double sum = 0, rows = 0;
    for (std::uint32_t i = 0; i < c.nodes(); ++i)
      for (std::uint32_t a = 0; a < c.actions(); ++a)
        if (const std::uint8_t u = c.node_used(i)[a]; u > 0) sum += u, rows += 1;
    return rows > 0 ? sum / rows : 0;
  }

 private:
  struct Forward final : clustering::MergeListener {
    planner::DecisionCycle* c = nullptr;
    void on_merge(std::uint32_t k, std::uint32_t r, std::uint32_t m) noexcept override { c->apply_merge(k, r, m); }
  };
  static sim::RenderConfig render_config() {
    sim::RenderConfig rc;
    rc.noise = 4;
    rc.drift = 0.2;
    return rc;
  }
  static sim::KinematicsConfig kinematics_config() {
    sim::KinematicsConfig kc;
    kc.slip = 0.05;
    kc.position_jitter = 0.1;
    kc.heading_jitter_deg = 3;
    return kc;
  }
  // The planner's shipped defaults (the schema's, as engram-planner and
  // engram-eval take them), with --plan path and --sweep-work N to compare.
  static planner::DecisionCycleConfig cycle_config(const Args& a, std::uint32_t nodes, std::uint32_t actions) {
    ConfigSchema schema;
    planner::add_policy_schema(schema);
    planner::add_belief_schema(schema);
    auto defaults = load_config_text(schema, "{}", "defaults", {});
    planner::DecisionCycleConfig dc;
    if (defaults) {
      dc.policy = planner::policy_config_from(defaults.value());
      planner::belief_config_into(defaults.value(), dc);
    } else {
      fmt::print(stderr, "engram-bench: {} (the struct defaults are used)\n", defaults.error().message);
    }
    if (a.str("plan", "value") == "path") dc.policy.plan = planner::PlanRule::Path;
    dc.policy.sweep_work = static_cast<std::uint32_t>(a.num("sweep-work", dc.policy.sweep_work));
    dc.chain = planner::ChainConfig{nodes, actions, 16};
    dc.policy.actions = dc.chain.actions;
    dc.ambiguous_below = 0;  // measure the cycle, not a robot waiting for an answer
    // --map experience|lattice: the decision cycle steps the map (--map-capacity experiences, 1024).
    const std::string kind = a.str("map", "none");
    dc.map.kind = kind == "experience" ? map::MapKind::Experience : kind == "lattice" ? map::MapKind::Lattice : map::MapKind::None;
    dc.map.capacity = static_cast<std::uint32_t>(a.num("map-capacity", 1024));
    dc.map.hypotheses = static_cast<std::uint32_t>(a.num("map-hypotheses", 64));
    // A full map leaves the robot in places it cannot map: it asks where it
    // is (the shipped belief.ambiguous_below), and step() wanders on.
    if (dc.map.kind != map::MapKind::None && defaults) planner::belief_config_into(defaults.value(), dc);
    return dc;
  }
  ShippedCycle(const Args& a, sim::World world, const clustering::FeatureConfig& fc, std::uint32_t nodes)
      : world_(std::move(world)),
        kc_(kinematics_config()),
        kin_(world_, kc_),
        renderer_(world_, kc_.headings, render_config()),
        fx_(fc),
        memory_(make(a.str("clusterer", "bsoc"), nodes, fx_.dims(),
                     a.str("features", "hog") == "hog" ? clustering::BsocMerge::Ward : clustering::BsocMerge::Distance)),
        cycle_(cycle_config(a, nodes, static_cast<std::uint32_t>(kin_.actions()))),
        nodes_(nodes),
        x_(static_cast<std::size_t>(fx_.dims())),
        pose_(kin_.jitter(world_.start)) {
    forward_.c = &cycle_;
    memory_->add_merge_listener(&forward_);
    cycle_.set_mode(planner::Mode::Explore, true);
  }

  sim::World world_;
  sim::KinematicsConfig kc_;
  sim::Kinematics kin_;
  sim::Renderer renderer_;
  clustering::FeatureExtractor fx_;
  std::unique_ptr<clustering::Clusterer> memory_;
  planner::DecisionCycle cycle_;
  Forward forward_;
  std::uint32_t nodes_;
  std::vector<float> x_;
  sim::Pose pose_;
  planner::ActuatorInput act_;
  std::int64_t now_ = 0;
  std::mt19937_64 rng_{3};
  std::array<std::vector<double>, 3> part_us_;
};

// Does a step cost the same after 100 000 steps as after 1 000? The shipped
// cycle (ShippedCycle, 512 nodes by default: the memory is full from step
// 512, so both windows run at capacity), 2 000 steps timed from step 1 000
// and from step 100 000; the ratio of the p50s, and of the p99s. This VM's
// speed drifts by a third within a minute, so the two windows are timed
// interleaved, 200 steps at a time, on two runs of the same seed: one held
// early, one taken to step 100 000 first.
int bench_constant_time(const Args& a) {
  apply_fifo(a);
  auto early = ShippedCycle::create(a, 512), late = ShippedCycle::create(a, 512);
  if (!early || !late) return 2;
  const long long window = 2000, slice = 200, late_at = a.num("steps", 100'000);
  late->run(0, late_at);
  early->run(0, 1000);
  const std::uint64_t early_sweeps0 = early->sweeps(), late_sweeps0 = late->sweeps();
  const std::uint64_t early_work0 = early->sweep_work(), late_work0 = late->sweep_work();
  std::vector<double> e, l;
  for (long long k = 0; k < window; k += slice) {
    for (double us : early->window(1000 + k, 1000 + k + slice)) e.push_back(us);
    for (double us : late->window(late_at + k, late_at + k + slice)) l.push_back(us);
  }
  const Summary se = summarize(e), sl = summarize(l);
  const auto pe = early->part_p50(), pl = late->part_p50();
  Json()
      .str("bench", "constant-time")
      .str("features", late->features())
      .integer("nodes", late->nodes())
      .integer("dims", late->dims())
      .integer("late_at", late_at)
      .num("early_p50_us", se.p50)
      .num("late_p50_us", sl.p50)
      .num("ratio", sl.p50 / se.p50)
      .num("early_p99_us", se.p99)
      .num("late_p99_us", sl.p99)
      .num("ratio_p99", sl.p99 / se.p99)
      .num("features_p50_us_early", pe[0])
      .num("features_p50_us_late", pl[0])
      .num("memory_p50_us_early", pe[1])
      .num("memory_p50_us_late", pl[1])
      .num("cycle_p50_us_early", pe[2])
      .num("cycle_p50_us_late", pl[2])
      .num("sweeps_per_step_early", static_cast<double>(early->sweeps() - early_sweeps0) / static_cast<double>(window))
      .num("sweeps_per_step_late", static_cast<double>(late->sweeps() - late_sweeps0) / static_cast<double>(window))
      .num("sweep_work_per_step_early", static_cast<double>(early->sweep_work() - early_work0) / static_cast<double>(window))
      .num("sweep_work_per_step_late", static_cast<double>(late->sweep_work() - late_work0) / static_cast<double>(window))
      .num("row_outcomes_early", early->mean_row_outcomes())
      .num("row_outcomes_late", late->mean_row_outcomes())
      .integer("early_transitions", static_cast<long long>(early->cycle().chain().transitions()))
      .integer("late_transitions", static_cast<long long>(late->cycle().chain().transitions()))
      .integer("fifo", a.num("fifo", 0))
      .print();
  return 0;
}

// The shipped cycle's latency (ShippedCycle, 1 024 nodes by default), timed
// per step over a window after 1 000 steps and again after --steps
// (default 100 000).
int bench_cycle(const Args& a) {
  apply_fifo(a);
  auto c = ShippedCycle::create(a, 1024);
  if (!c) return 2;
  const long long window = 2000, steps = a.num("steps", 100'000);
  c->run(0, 1000);
  const Summary e = summarize(c->window(1000, 1000 + window));
  fmt::print(stderr, "cycle: early window done, running to {} steps\n", steps);
  c->run(1000 + window, steps);
  const Summary l = summarize(c->window(steps, steps + window));
  Json()
      .str("bench", "cycle")
      .str("clusterer", a.str("clusterer", "bsoc"))
      .str("features", c->features())
      .str("plan", a.str("plan", "value"))
      .str("map", a.str("map", "none"))
      .integer("experiences", c->cycle().uses_map() ? c->cycle().experience_map().size() : 0)
      .integer("nodes", c->nodes())
      .integer("dims", c->dims())
      .integer("steps", steps)
      .num("early_p50_us", e.p50)
      .num("early_p99_us", e.p99)
      .num("late_p50_us", l.p50)
      .num("late_p99_us", l.p99)
      .num("late_max_us", l.max)
      .num("ratio_p50", l.p50 / e.p50)
      .integer("transitions", static_cast<long long>(c->cycle().chain().transitions()))
      .integer("fifo", a.num("fifo", 0))
      .print();
  return 0;
}

int bench_render(const Args& a) {
  apply_fifo(a);
  const std::string file = a.str("world", std::string(kSourceDir) + "/config/worlds/default.yaml");
  auto world = sim::load_world(file);
  if (!world) {
    fmt::print(stderr, "engram-bench: {}\n", world.error().message);
    return 2;
  }
  sim::RenderConfig rc;
  rc.width = static_cast<int>(a.num("width", 160));
  rc.height = static_cast<int>(a.num("height", 120));
  sim::Renderer r(*world, 8, rc);
  sim::Kinematics kin(*world, {});
  sim::OptimalPaths paths(*world, kin);
  const auto& states = paths.states();
  const long long frames = a.num("frames", 20000);
  std::uint64_t checksum = 0;
  const auto t0 = rt::monotonic_ns();
  for (long long i = 0; i < frames; ++i) {
    const cv::Mat& img = r.render(states[static_cast<std::size_t>(i) % states.size()], static_cast<std::uint64_t>(i));
    checksum += img.at<cv::Vec3b>(img.rows / 2, img.cols / 2)[0];
  }
  const double secs = static_cast<double>(rt::monotonic_ns() - t0) / 1e9;
  Json()
      .str("bench", "render")
      .integer("width", rc.width)
      .integer("height", rc.height)
      .integer("frames", frames)
      .num("frames_per_s", static_cast<double>(frames) / secs)
      .num("us_per_frame", secs * 1e6 / static_cast<double>(frames))
      .integer("checksum", static_cast<long long>(checksum))
      .print();
  return 0;
}

}  // namespace engram::bench
