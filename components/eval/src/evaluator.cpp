#include "engram/eval/evaluator.hpp"
#include "engram/eval/node_tally.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "engram/clustering/memory_service.hpp"
#include "engram/planner/planner_files.hpp"
#include "engram/sim/optimal_paths.hpp"

#include <span>

namespace engram::sim {
namespace {

using clustering::kNoNode;
using planner::Action;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : "null"; }

// Forwards the memory's merges to the decision cycle (chain, belief, ids).
struct MergeForward final : clustering::MergeListener {
  planner::DecisionCycle* cycle = nullptr;
  std::uint32_t* goal = nullptr;  // the evaluator's copy of the goal node
  void on_merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept override {
    cycle->apply_merge(kept, removed, moved);
    *goal = planner::merged_id(*goal, kept, removed, moved);
  }
};


// Diagnostic memory: the running mean of each true state's views.
struct LabelledMemory {
  std::size_t dims = 0;
  std::vector<float> protos;  // states x dims
  std::vector<double> counts;
  std::vector<std::pair<float, std::uint32_t>> order;
  void learn(std::size_t state, const float* x) {
    counts[state] += 1;
    float* p = &protos[state * dims];
    for (std::size_t i = 0; i < dims; ++i) p[i] += (x[i] - p[i]) / static_cast<float>(counts[state]);
  }
  // The nearest learned states, nearest first, into the percept's matches.
  std::uint32_t match(const float* x, planner::PerceptInput* in) {
    order.clear();
    for (std::size_t s = 0; s < counts.size(); ++s) {
      if (counts[s] == 0) continue;
      double sum = 0;
      for (std::size_t i = 0; i < dims; ++i) {
        const double e = x[i] - protos[s * dims + i];
        sum += e * e;
      }
      order.emplace_back(static_cast<float>(std::sqrt(sum)), static_cast<std::uint32_t>(s));
    }
    if (order.empty()) return kNoNode;
    const std::size_t k = std::min<std::size_t>(order.size(), planner::kMaxMatches);
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k), order.end());
    if (in) {
      in->match_count = static_cast<std::uint32_t>(k);
      for (std::size_t j = 0; j < k; ++j) in->matches[j] = clustering::Match{order[j].second, order[j].first};
    }
    return order[0].second;
  }
};

// A rendered image as the bytes of a camera frame (the renderer draws RGB).
clustering::Image image_of(const cv::Mat& m) {
  return clustering::Image{m.data, m.total() * m.elemSize(), m.cols, m.rows,
                           m.channels() == 3 ? clustering::PixelFormat::Rgb8 : clustering::PixelFormat::Gray8};
}

// One closed-loop step's perception: render, then engram-clustering's own
// MemoryService (features, whitening, learn or classify), and the percept
// it would publish.
struct Perception {
  Renderer& renderer;
  clustering::MemoryService& svc;
  std::vector<float> x;
  std::uint64_t frame = 0;
  const OptimalPaths* oracle = nullptr;  // perfect memory: node = true state
  const OptimalPaths* states = nullptr;  // the simulator's labels, for the labelled memory
  LabelledMemory* labelled = nullptr;    // diagnostic: per-state prototypes
  clustering::PerceptResult result;
  /// Features of an image into out, mapped as the frames are (the map is
  /// learned only from the frames given to see()).
  void extract(const cv::Mat& img, float* out) { (void)svc.view_features(image_of(img), out); }
  /// `turn`: what the view is for the whitening (clustering::kNotAnOutcome,
  /// or the turn of the action it is the outcome of), as engram-clustering
  /// tells from the actuator's state.
  planner::PerceptInput see(const Pose& p, bool learn, std::int64_t stamp, int turn) {
    planner::PerceptInput in;
    in.frame_seq = ++frame;
    in.frame_stamp_ns = stamp;
    if (labelled) {
      extract(renderer.render(p, frame), x.data());
      const auto s = static_cast<std::size_t>(states->state_index(p));
      if (learn) labelled->learn(s, x.data());
      in.node = labelled->match(x.data(), &in);
      return in;
    }
    if (oracle) {
      in.node = static_cast<std::uint32_t>(oracle->state_index(p));
      in.matches[0] = clustering::Match{in.node, 0.0f};
      in.match_count = 1;
      return in;
    }
    (void)svc.step(image_of(renderer.render(p, frame)), learn, result, turn);
    in.node = result.best.node;
    in.match_count = static_cast<std::uint32_t>(result.match_count);
    std::copy_n(result.matches.begin(), result.match_count, in.matches.begin());
    return in;
  }
};

}  // namespace

std::string EvalResult::json() const {
  std::string help = "{";
  bool first = true;
  for (const auto& [k, v] : help_requests) {
    help += fmt::format("{}\"{}\": {}", first ? "" : ", ", k, v);
    first = false;
  }
  help += "}";
  std::string ends = "{";
  first = true;
  for (const auto& [k, v] : episode_ends) {
    ends += fmt::format("{}\"{}\": {}", first ? "" : ", ", k, v);
    first = false;
  }
  ends += "}";
  return fmt::format(
      "{{\"world\": \"{}\", \"clusterer\": \"{}\", \"nodes\": {}, \"nodes_used\": {}, \"train_steps\": {}, "
      "\"goals\": {}, \"seed\": {}, \"operator\": \"{}\", \"success_rate\": {}, \"goal_node_rate\": {}, "
      "\"steps_ratio_mean\": {}, \"steps_ratio_median\": {}, \"help_requests\": {}, \"episode_ends\": {}, \"overrides\": {}, "
      "\"quantization_error\": {}, \"topographic_error\": {}, \"train_steps_per_second\": {}, "
      "\"steps_per_second\": {}, \"total_steps\": {}, \"coverage\": {}, \"place_purity\": {}, \"nodes_per_place\": {}, "
      "\"goal_recognition\": {}, \"percept_accuracy\": {}, \"belief_accuracy\": {}, \"success_recognised\": {}, "
      "\"success_unrecognised\": {}, \"unrecognised_goals\": {{\"no_node\": {}, \"never_seen\": {}}}, "
      "\"relabelled\": {}, \"whitened_at\": {}, \"map\": \"{}\", \"experiences\": {}, \"localisation_accuracy\": {}, "
      "\"experiences_per_place\": {}, \"shared_experiences\": {}, \"relocalisations\": {}, \"map_full\": {}, \"unmapped_steps\": {}, "
      "\"lost_steps\": {{\"p50\": {}, \"p95\": {}, \"never_localised\": {}}}, \"localise_steps\": {}, "
      "\"unseen_goals\": {{\"goals\": {}, \"found\": {}, \"reached\": {}}}, "
      "\"goal_questions\": {{\"with_truth\": {}, \"answered\": {}}}}}",
      world, clusterer, nodes, nodes_used, train_steps, goals, seed, operator_kind, num(success_rate),
      num(goal_node_rate), num(steps_ratio_mean), num(steps_ratio_median), help, ends, overrides, num(quantization_error),
      num(topographic_error), num(train_steps_per_second), num(steps_per_second), total_steps, num(coverage), num(place_purity),
      num(nodes_per_place), num(goal_recognition), num(percept_accuracy), num(belief_accuracy), num(success_recognised),
      num(success_unrecognised), unrecognised_no_node, unrecognised_never_seen, num(relabelled), whitened_at, map_kind, experiences,
      num(localisation_accuracy), num(experiences_per_place), num(shared_experiences), relocalisations, map_full, unmapped_steps,
      num(lost_steps_p50), num(lost_steps_p95), never_localised,
      localise_steps < 0 ? std::string("null") : std::to_string(localise_steps), unseen_goals, unseen_found, unseen_reached,
      goal_questions_with_truth, goal_questions_answered);
}

static planner::DecisionCycleConfig decision_config(const EvalConfig& cfg, std::uint32_t nodes, std::uint32_t actions) {
  planner::DecisionCycleConfig dc = cfg.decision;
  // A perfect memory's nodes are the true states: a map would add nothing.
  if (cfg.oracle_memory || cfg.labelled_memory) dc.map.kind = map::MapKind::None;
  dc.chain = planner::ChainConfig{nodes, actions, cfg.max_successors};
  dc.policy = cfg.policy;
  dc.policy.actions = actions;
  dc.policy.seed = cfg.seed;
  return dc;
}

namespace {

// One run of the evaluator: the simulated body and world, the robot's
// memory and decision cycle, and what is counted. The members are named as
// the steps use them; the steps run in the order run() calls them, so the
// same seed gives the same figures.
struct EvalRun {
  EvalRun(const World& w, const EvalConfig& c, const KinematicsConfig& kcfg, std::unique_ptr<clustering::MemoryService> s)
      : world(w),
        cfg(c),
        kin(w, kcfg),
        svc(std::move(s)),
        memory(&svc->memory()),
        dims(svc->features().dims()),
        optimal(w, kin),
        states(static_cast<std::uint32_t>(optimal.states().size())),
        actions(static_cast<std::uint32_t>(kin.actions())),
        labelled(c.labelled_memory && !c.oracle_memory),
        by_state(c.oracle_memory || labelled),  // node ids are state indices
        // The same decision cycle as engram-planner: what is scored drives the robot.
        cycle(decision_config(c, by_state ? states : memory->capacity(), actions)),
        renderer(w, c.kinematics.headings, c.render),
        ideal(w, c.kinematics.headings, exact(c.render)),  // the oracle operator's exact view
        see{renderer, *svc, std::vector<float>(static_cast<std::size_t>(dims)), 0, c.oracle_memory ? &optimal : nullptr,
            &optimal, nullptr, {}},
        lab{static_cast<std::size_t>(dims),
            std::vector<float>(labelled ? static_cast<std::size_t>(states) * static_cast<std::size_t>(dims) : 0, 0.0f),
            std::vector<double>(labelled ? states : 0, 0.0), {}},
        map_on(cycle.uses_map()),
        rng(c.seed * 7919 + 17) {
    forward.cycle = &cycle;
    forward.goal = &goal_node;
    memory->add_merge_listener(&forward);
    tally.seen.resize(memory->capacity());
    memory->add_merge_listener(&tally);
    if (labelled) see.labelled = &lab;
    exp_tally.seen.resize(map_on ? cycle.experience_map().capacity() : 0);
    r.world = world.name;
    r.clusterer = clustering::to_string(cfg.clusterer.kind);
    r.operator_kind = cfg.oracle ? "oracle" : "none";
    r.nodes = cycle.chain().nodes();
    if (cfg.oracle_memory) r.clusterer = "oracle";
    else if (labelled) r.clusterer = "labelled";
    r.train_steps = cfg.train_steps;
    r.goals = cfg.goals;
    r.seed = cfg.seed;
    for (const char* reason : {"no_path", "over_estimate", "ambiguous"}) r.help_requests[reason] = 0;
    for (const char* end : {"reached", "stopped_elsewhere", "asked_for_help", "step_limit"}) r.episode_ends[end] = 0;
  }
  EvalRun(const EvalRun&) = delete;  // the memory's listeners point into it
  EvalRun& operator=(const EvalRun&) = delete;

  static RenderConfig exact(RenderConfig rc) {
    rc.noise = 0;
    rc.drift = 0;
    return rc;
  }

  // --memory-from: the memory and the chain (or map) another run saved.
  Status load_memory(const std::string& dir) {
    if (auto st = svc->load(dir + "/memory.mem"); !st) return make_error(st.error().message, 2);
    if (auto st = planner::load_planner_file(dir + "/chain.mem", cycle, nullptr); !st) return make_error(st.error().message, 2);
    return {};
  }

  // save_memory: this run's memory and chain (or map), for another run.
  Status save_memory(const std::string& dir) {
    if (auto st = clustering::save_clusterer(dir + "/memory.mem", svc->memory()); !st) return st;
    return planner::save_planner_file(dir + "/chain.mem", cycle, nullptr);
  }

  Result<EvalResult> run(const Progress& progress) {
    if (!cfg.memory_from.empty())
      if (auto st = load_memory(cfg.memory_from); !st) return st.error();
    train(progress);
    measure();
    // ---- goal episodes ----
    std::uniform_int_distribution<std::size_t> pick(0, reachable.size() - 1);
    const auto t_goals = std::chrono::steady_clock::now();
    std::vector<float> goal_x(static_cast<std::size_t>(dims));
    for (std::uint32_t g = 0; g < cfg.goals; ++g) {
      episode(g, pick, goal_x);
      if (progress) progress("goals", g + 1, cfg.goals);
    }
    summarize(seconds_since(t_goals));
    if (!cfg.save_memory.empty())
      if (auto st = save_memory(cfg.save_memory); !st) return st.error();
    return r;
  }

  int major_of(std::uint32_t n) { return by_state ? static_cast<int>(n) : tally.state_of(n); }
  // The true states each experience's sure views came from (the map never sees it).
  int exp_major(std::uint32_t e) { return exp_tally.state_of(e); }

  // What the next view is to the whitening, as engram-clustering tells it
  // from the actuator's state: the outcome of the action just applied (its
  // turn), the first view after the body was carried elsewhere (turn 0: no
  // pair spans it), or no outcome at all (next_turn).
  const planner::CycleOutput& cycle_once(const Pose& at, bool learn, bool has_override, Action override_action) {
    const planner::PerceptInput percept = see.see(at, learn, now, next_turn);
    next_turn = clustering::kNotAnOutcome;
    ++views_seen;
    if (r.whitened_at == 0 && svc->whitener().active()) r.whitened_at = views_seen;
    last_percept = percept;
    if (learn && !by_state) tally.learned(percept.node, optimal.state_index(at));
    planner::CycleInput in;
    in.now_ns = now;
    in.percept = &percept;
    in.percept_fresh = true;
    in.actuator = &act;
    in.has_override = has_override;
    in.override_action = override_action;
    const std::uint32_t kept = cycle.history().size();
    const planner::CycleOutput& out = cycle.step(in);
    if (!cfg.walk_file.empty() && cycle.history().size() != kept) {
      walk_states.push_back(optimal.state_index(at));
      walk_poses.push_back(WalkPose{at.x, at.y, at.heading, act.has_odometry ? act.odometry : map::Odometry{}});
    }
    // The evaluator's own record of which true state each experience's sure
    // views came from; the map never sees it.
    if (map_on && out.decided &&
        cycle.experience_map().current_probability() > cycle.experience_map().config().sure)
      exp_tally.learned(out.node, optimal.state_index(at));
    now += kCycleNs;
    return out;
  }

  void act_on(Pose& at, const planner::CycleOutput& out) {
    const Pose from = at;
    const StepResult moved = kin.step(at, out.decision.action);
    at = moved.pose;
    act = planner::ActuatorInput{out.decision_seq, true, now - kCycleNs / 2};
    // What the wheels measured: all the map is told of the motion.
    act.has_odometry = true;
    act.odometry = kin.odometry(from, out.decision.action, moved);
    next_turn = out.decision.action == Action::SpinLeft ? 1 : out.decision.action == Action::SpinRight ? -1 : 0;
  }

  void train(const Progress& progress) {
    // ---- training: explore from the start, learning on ----
    pose = kin.jitter(world.start);
    // diagnose.true_chain: the same walk's transitions between true states.
    planner::MarkovChain truth(cfg.true_chain ? cycle.chain().config() : planner::ChainConfig{1, 1, 1});
    cycle.set_mode(planner::Mode::Explore, true);
    const auto t_train = std::chrono::steady_clock::now();
    visited.assign(states, 0);
    for (std::uint32_t s = 0; s < cfg.train_steps; ++s) {
      if (const int st = optimal.state_index(pose); st >= 0) visited[static_cast<std::size_t>(st)] = 1;
      const planner::CycleOutput& out = cycle_once(pose, true, false, Action::Stop);
      if (out.decided && out.decision.action != Action::Stop) {
        const int from = cfg.true_chain ? optimal.state_index(pose) : 0;
        act_on(pose, out);
        if (cfg.true_chain)
          truth.record(static_cast<std::uint32_t>(from), static_cast<std::uint32_t>(planner::index_of(out.decision.action)),
                       static_cast<std::uint32_t>(optimal.state_index(pose)));
      }
      if (progress && (s % 250 == 0 || s + 1 == cfg.train_steps)) progress("train", s + 1, cfg.train_steps);
    }
    if (cfg.true_chain) {
      std::vector<planner::Successor> row;
      for (std::uint32_t i = 0; i < truth.nodes(); ++i)
        for (std::uint32_t a = 0; a < truth.actions(); ++a) {
          row.assign(truth.successors(i, a).begin(), truth.successors(i, a).end());
          std::sort(row.begin(), row.end(), [](const auto& x, const auto& y) { return x.count > y.count; });
          cycle.chain().set_row(i, a, row);
        }
    }
    if (const int st = optimal.state_index(pose); st >= 0) visited[static_cast<std::size_t>(st)] = 1;
    r.train_steps_per_second = cfg.train_steps / std::max(1e-9, seconds_since(t_train));
    // The night after the day's exploration: the chain re-learned from it
    // (with consolidation.history > 0; engram-planner does the same when
    // exploring ends).
    if (!cfg.walk_file.empty()) write_walk();
    if (!cfg.oracle_memory && !cfg.true_chain) r.relabelled = cycle.consolidate().relabelled;
    cycle.set_mode(planner::Mode::Seek, cfg.learn_in_episodes);
  }

  // diagnose.walk_file: the walk the chain learned from, with its true states.
  void write_walk() {
    std::FILE* f = std::fopen(cfg.walk_file.c_str(), "w");
    if (!f) return;
    const planner::History& h = cycle.history();
    const std::size_t n = std::min<std::size_t>(h.size(), walk_states.size());
    for (std::size_t i = 0; i < n; ++i) {
      const planner::History::Step& st = h.at(static_cast<std::uint32_t>(h.size() - n + i));
      const WalkPose& wp = walk_poses[walk_poses.size() - n + i];
      std::fprintf(f, "%u %d %d %d %d %.4f %.4f", st.action, walk_states[walk_states.size() - n + i], wp.x, wp.y,
                   wp.heading, wp.odo.forward_m, wp.odo.turn_rad);
      for (std::uint8_t k = 0; k < st.count; ++k) std::fprintf(f, " %u %.6g", st.matches[k].node, st.matches[k].distance);
      std::fprintf(f, "\n");
    }
    std::fclose(f);
  }

  // Coverage, and the memory's quality on the views of every reachable pose.
  void measure() {
    // Map quality on the views of every reachable pose (up to 2000, seeded sample).
    reachable = optimal.reachable_from(world.start);
    if (!reachable.empty()) {
      std::size_t seen = 0;
      for (const Pose& p : reachable)
        if (const int st = optimal.state_index(p); st >= 0) seen += visited[static_cast<std::size_t>(st)] != 0;
      r.coverage = static_cast<double>(seen) / static_cast<double>(reachable.size());
    }
    if (!by_state) {
      std::vector<Pose> sample = reachable;
      std::shuffle(sample.begin(), sample.end(), rng);
      if (sample.size() > 2000) sample.resize(2000);
      std::vector<float> views;
      for (const Pose& p : sample) {
        see.extract(renderer.render(kin.jitter(p), see.frame + 1), see.x.data());
        views.insert(views.end(), see.x.begin(), see.x.end());
      }
      r.quantization_error = clustering::quantization_error(*memory, views, dims);
      r.topographic_error = clustering::topographic_error(*memory, views, dims);
      // Place purity: three fresh views of every reachable state; a view counts
      // when its node stands mostly for its own state (the node's majority).
      const std::size_t n_states = std::min<std::size_t>(reachable.size(), 2000);
      std::vector<std::uint32_t> view_node(n_states * 3);
      std::map<std::uint32_t, std::map<std::size_t, std::uint32_t>> by_node;
      double distinct = 0;
      for (std::size_t s2 = 0; s2 < n_states; ++s2) {
        std::set<std::uint32_t> nodes;
        for (std::size_t k = 0; k < 3; ++k) {
          see.extract(renderer.render(kin.jitter(reachable[s2]), see.frame + 1 + s2 * 3 + k), see.x.data());
          const std::uint32_t n = memory->classify(see.x.data()).node;
          view_node[s2 * 3 + k] = n;
          ++by_node[n][s2];
          nodes.insert(n);
        }
        distinct += static_cast<double>(nodes.size());
      }
      std::size_t pure = 0;
      for (std::size_t s2 = 0; s2 < n_states; ++s2)
        for (std::size_t k = 0; k < 3; ++k) {
          const auto& counts = by_node[view_node[s2 * 3 + k]];
          std::size_t major = s2;
          std::uint32_t best_c = 0;
          for (const auto& [st, c] : counts)
            if (c > best_c) {
              best_c = c;
              major = st;
            }
          pure += major == s2;
        }
      r.place_purity = n_states ? static_cast<double>(pure) / static_cast<double>(n_states * 3) : 0;
      r.nodes_per_place = n_states ? distinct / static_cast<double>(n_states) : 0;
    }
  }

  // The loss figures: is this node the true state's (by the tally)?
  bool labelled_as(std::uint32_t node, const Pose& p) { return major_of(node) == optimal.state_index(p); }

  // The oracle operator's answer to "where am I": the node of the exact view
  // of the true pose.
  std::uint32_t true_node(const Pose& p) {
    if (by_state) return static_cast<std::uint32_t>(optimal.state_index(p));
    Pose exact_pose = p;
    exact_pose.off_x = exact_pose.off_y = exact_pose.off_heading_deg = 0;
    see.extract(ideal.render(exact_pose, 0), see.x.data());
    return memory->classify(see.x.data()).node;
  }

  // The oracle's answer with the map: the experience standing for the true
  // state that most views were placed on.
  std::uint32_t true_experience(const Pose& p) {
    const int st = optimal.state_index(p);
    std::uint32_t best_e = kNoNode, best_c = 0;
    for (std::uint32_t e = 0; e < exp_tally.seen.size(); ++e) {
      if (exp_major(e) != st) continue;
      const std::uint32_t c = exp_tally.seen[e].at(st);
      if (c > best_c) {
        best_c = c;
        best_e = e;
      }
    }
    return best_e;
  }

  // The true state a chain node stands for most: an experience's (map) or a memory node's.
  int state_of_node(std::uint32_t n) { return map_on ? exp_major(n) : major_of(n); }

  // A goal: a random start and goal pose apart, the goal's picture given
  // to the cycle. Whether the picture names the goal's own node.
  bool choose_goal(std::uniform_int_distribution<std::size_t>& pick, std::vector<float>& goal_x, Pose& start, Pose& goal,
                   int& best) {
    do {
      start = reachable[pick(rng)];
      goal = reachable[pick(rng)];
      optimal.set_goal(goal);
      best = optimal.distance(start);
    } while (best <= 0);
    ++g_seq;
    // The goal image: a view at the goal pose, as a person's photo of the place.
    see.extract(renderer.render(kin.jitter(goal), see.frame + 1), goal_x.data());
    goal_node = cfg.oracle_memory ? static_cast<std::uint32_t>(optimal.state_index(goal)) : memory->classify(goal_x.data()).node;
    if (labelled) goal_node = cfg.true_goal ? static_cast<std::uint32_t>(optimal.state_index(goal)) : lab.match(goal_x.data(), nullptr);
    goal_unseen = false;
    svc->stop_watching();
    if (by_state) {
      cycle.set_goal(goal_node);
    } else if (cfg.goal_match_max > 0 && !(memory->classify(goal_x.data()).distance <= cfg.goal_match_max)) {
      // No place looks like the picture: the robot searches for it, and the
      // memory says when a view is the place (as engram-clustering does).
      goal_unseen = true;
      ++r.unseen_goals;
      cycle.set_unknown_goal();
      svc->watch_goal(g_seq, goal_x.data());
    } else {
      std::array<clustering::Match, planner::kMaxMatches> gm{};
      const std::size_t gn = memory->last_matches(std::span(gm.data(), gm.size()));
      cycle.set_goal(std::span<const clustering::Match>(gm.data(), gn));
    }
    const bool recognised = labelled_as(goal_node, goal);
    goals_recognised += recognised;
    if (!recognised && !by_state) {
      const NodeTally::StateCount c = tally.count_of(optimal.state_index(goal));
      r.unrecognised_no_node += c.nodes == 0;
      r.unrecognised_never_seen += c.views == 0;
    }
    return recognised;
  }

  void episode(std::uint32_t g, std::uniform_int_distribution<std::size_t>& pick, std::vector<float>& goal_x) {
    Pose start, goal;
    int best = 0;
    const bool recognised = choose_goal(pick, goal_x, start, goal, best);
    pose = kin.jitter(start);
    cycle.relocated();  // carried to the start: no transition to learn, no belief to keep
    next_turn = 0;
    // A memory from another run, at a random pose: the robot finds where it
    // is before its first goal; those steps are its own, not the goal's.
    const bool localise_first = g == 0 && !cfg.memory_from.empty();
    const bool unseen = goal_unseen;
    bool found = false;
    if (localise_first) cycle.begin_localising();
    std::uint32_t localise_steps = 0;
    const std::uint32_t localise_cycles = localise_first ? 4 * cycle.config().localise_max_steps : 0;
    // A place never seen is searched for first: the search's steps are on top.
    const auto limit = static_cast<std::uint32_t>(std::ceil(cfg.step_limit * best)) + (unseen ? cycle.config().search_steps : 0);
    std::uint32_t steps = 0;
    std::int64_t localised_at = -1;  // the steps taken when the belief first stood for the true state
    bool override_next = false, success = false, reached_node = false;
    const char* end = "step_limit";
    for (std::uint32_t c = 0; c < limit * 4 + 16 + localise_cycles && steps < limit; ++c) {
      const bool ov = override_next;
      const Action ova = ov ? optimal.best_action(pose) : Action::Stop;
      override_next = false;
      const planner::CycleOutput& out = cycle_once(pose, cfg.learn_in_episodes, ov, ova);
      ++loop_steps;
      if (unseen && !found && see.result.goal_found) {  // the view is the place the picture shows
        found = true;
        ++r.unseen_found;
        goal_node = svc->found_goal().node;
        cycle.found_goal(goal_node);
      }
      if (ov) ++r.overrides;
      if (!out.decided) continue;
      if (map_on ? cycle.policy().is_goal(out.node) : out.node == goal_node) reached_node = true;
      ++decisions;
      percepts_right += labelled_as(last_percept.node, pose);
      const bool belief_right = map_on ? exp_major(out.node) == optimal.state_index(pose) : labelled_as(out.node, pose);
      beliefs_right += belief_right;
      if (belief_right && localised_at < 0) localised_at = steps + localise_steps;
      const planner::Decision& d = out.decision;
      if (g < cfg.trace_goals) print_trace(g, c, out);
      if (d.goal_reached) {  // the robot believes it is there and stops
        end = pose == goal ? "reached" : "stopped_elsewhere";
        break;
      }
      if (d.help == planner::HelpReason::AmbiguousGoal) {
        // "Which place?": the robot goes on meanwhile. The oracle operator
        // answers with the candidate that stands for the goal's state.
        ++r.help_requests[planner::to_string(d.help)];
        const int truth = optimal.state_index(goal);
        std::uint32_t chosen = kNoNode;
        for (std::uint32_t j = 0; j < out.candidate_count && chosen == kNoNode; ++j)
          if (state_of_node(out.candidates[j].node) == truth) chosen = out.candidates[j].node;
        r.goal_questions_with_truth += chosen != kNoNode;
        if (cfg.oracle && chosen != kNoNode) {
          goal_node = chosen;
          cycle.set_goal(chosen);
          ++r.goal_questions_answered;
        }
      } else if (d.help != planner::HelpReason::None) {
        ++r.help_requests[planner::to_string(d.help)];
        if (unseen && !found && d.help == planner::HelpReason::NoPath) {
          end = "not_found";  // searched for the place the picture shows, and gave up
          break;
        }
        if (!cfg.oracle) {
          end = "asked_for_help";
          break;
        }
        if (d.help == planner::HelpReason::Ambiguous) cycle.locate(map_on ? true_experience(pose) : true_node(pose));
        else override_next = true;
        continue;
      }
      if (d.action == Action::Stop) continue;
      act_on(pose, out);
      if (cycle.localising()) {  // a step to find where it is; the goal waits
        ++localise_steps;
        continue;
      }
      ++steps;
      // A place never seen counts only once the robot knows it is there
      // (its view found it): driving through it while searching is not
      // reaching it.
      if (pose == goal && (!unseen || found)) {
        success = true;
        end = "reached";
        break;
      }
    }
    if (unseen && success) {
      ++r.unseen_reached;
      end = "reached_unseen";  // a place never seen: found by searching, then reached
    }
    ++r.episode_ends[end];
    if (localise_first) r.localise_steps = localise_steps;
    lost.push_back(static_cast<double>(localised_at >= 0 ? localised_at : steps + localise_steps));
    if (localised_at < 0) ++r.never_localised;
    if (success) {
      ++successes;
      ++(recognised ? reached_recognised : reached_unrecognised);
      ratios.push_back(static_cast<double>(steps) / best);
    }
    // The goal node counts as reached if the robot perceived it at some cycle
    // (for a success, the view at the final pose).
    if (success && !reached_node) reached_node = see.see(pose, false, now, clustering::kNotAnOutcome).node == goal_node;
    node_reached += reached_node;
  }

  // diagnose.trace_goals: a cycle of the first goals, to stderr.
  void print_trace(std::uint32_t g, std::uint32_t c, const planner::CycleOutput& out) {
    const planner::Decision& d = out.decision;
  fmt::print(stderr, "g{} c{} true {:3d} d2goal {:2d} | percept {:4d} (maj {:3d}) belief {:4d} (maj {:3d}) p {:.2f} | act {} opt {} plen {} help {}\n", g, c,
                 optimal.state_index(pose), optimal.distance(pose), last_percept.node, major_of(last_percept.node), out.node,
                 state_of_node(out.node), out.node_probability, planner::to_string(d.action), planner::to_string(optimal.best_action(pose)),
                 d.plan_length, planner::to_string(d.help));
  if (out.node < cycle.chain().nodes()) {
      // The belief's node: each action's Q and its learned outcomes
      // (node, the state it stands for most, count, value), to see which
      // outcomes a choice rests on.
      const planner::MarkovChain& ch = cycle.chain();
      const planner::ValuePlanner& vp = cycle.policy().values();
      for (std::uint32_t a = 0; a < ch.actions(); ++a) {
        fmt::print(stderr, "    {:<10} q {:6.1f} :", planner::to_string(planner::action_of(static_cast<int>(a))), vp.q(ch, out.node, a));
        for (const planner::Successor& s2 : ch.successors(out.node, a))
          fmt::print(stderr, "  {} (maj {}) x{} V {:.1f};", s2.node, state_of_node(s2.node), s2.count, vp.value(s2.node));
        fmt::print(stderr, "\n");
      }
    }
  }

  void summarize(double goal_secs) {
    r.success_rate = cfg.goals ? static_cast<double>(successes) / cfg.goals : 0;
    r.goal_node_rate = cfg.goals ? static_cast<double>(node_reached) / cfg.goals : 0;
    if (!cfg.oracle_memory && cfg.goals && decisions) {
      r.goal_recognition = static_cast<double>(goals_recognised) / cfg.goals;
      if (goals_recognised) r.success_recognised = static_cast<double>(reached_recognised) / static_cast<double>(goals_recognised);
      if (goals_recognised < cfg.goals)
        r.success_unrecognised = static_cast<double>(reached_unrecognised) / static_cast<double>(cfg.goals - goals_recognised);
      r.percept_accuracy = static_cast<double>(percepts_right) / static_cast<double>(decisions);
      r.belief_accuracy = static_cast<double>(beliefs_right) / static_cast<double>(decisions);
    }
    if (!lost.empty() && !cfg.oracle_memory) {
      std::vector<double> v = lost;
      std::sort(v.begin(), v.end());
      auto at = [&v](double q) { return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))]; };
      r.lost_steps_p50 = at(0.5);
      r.lost_steps_p95 = at(0.95);
    }
    if (!ratios.empty()) {
      double sum = 0;
      for (double v : ratios) sum += v;
      r.steps_ratio_mean = sum / static_cast<double>(ratios.size());
      std::sort(ratios.begin(), ratios.end());
      const std::size_t n = ratios.size();
      r.steps_ratio_median = n % 2 ? ratios[n / 2] : (ratios[n / 2 - 1] + ratios[n / 2]) / 2;
    } else {
      r.steps_ratio_mean = r.steps_ratio_median = std::numeric_limits<double>::quiet_NaN();
    }
    r.total_steps = cfg.train_steps + loop_steps;
    r.steps_per_second = static_cast<double>(loop_steps) / std::max(1e-9, goal_secs);
    r.nodes_used = by_state ? states : memory->node_count();
    if (map_on) {
      const map::ExperienceMap& em = cycle.experience_map();
      r.map_kind = map::to_string(em.config().kind);
      r.unmapped_steps = cycle.unmapped_steps();
      r.experiences = em.size();
      r.relocalisations = em.relocalisations();
      r.map_full = em.full_drops();
      if (decisions) r.localisation_accuracy = static_cast<double>(beliefs_right) / static_cast<double>(decisions);
      std::map<int, std::uint32_t> per_state;
      std::uint32_t shared = 0, counted = 0;
      for (std::uint32_t e = 0; e < em.size(); ++e) {
        const std::map<int, std::uint32_t>& views = exp_tally.seen[e];
        if (views.empty()) continue;
        ++counted;
        ++per_state[exp_major(e)];
        std::uint32_t total = 0, big = 0;
        for (const auto& [st, c] : views) total += c;
        for (const auto& [st, c] : views) big += 5 * c >= total;
        shared += big >= 2;
      }
      if (!per_state.empty()) {
        double sum = 0;
        for (const auto& [st, n] : per_state) sum += n;
        r.experiences_per_place = sum / static_cast<double>(per_state.size());
      }
      if (counted) r.shared_experiences = static_cast<double>(shared) / counted;
    }
  }

  const World& world;
  const EvalConfig& cfg;
  Kinematics kin;
  std::unique_ptr<clustering::MemoryService> svc;
  clustering::Clusterer* memory;
  int dims;
  OptimalPaths optimal;
  std::uint32_t states, actions;
  bool labelled, by_state;
  planner::DecisionCycle cycle;
  Renderer renderer, ideal;
  Perception see;
  LabelledMemory lab;
  std::uint32_t goal_node = kNoNode;
  MergeForward forward;
  NodeTally tally;
  EvalResult r;
  // A simulated clock: each cycle takes 10 ms, and the actuator finishes an
  // action within the cycle that applied it, so the next frame is captured
  // after it is done (the rule the cycle learns by).
  static constexpr std::int64_t kCycleNs = 10'000'000;
  std::int64_t now = 0;
  planner::ActuatorInput act;
  planner::PerceptInput last_percept;
  bool map_on;
  NodeTally exp_tally;
  int next_turn = clustering::kNotAnOutcome;
  std::uint64_t views_seen = 0;
  Pose pose;
  std::vector<char> visited;
  std::mt19937_64 rng;
  std::vector<Pose> reachable;
  std::uint64_t goals_recognised = 0, decisions = 0, percepts_right = 0, beliefs_right = 0;
  std::uint64_t reached_recognised = 0, reached_unrecognised = 0;
  std::vector<double> ratios;
  std::vector<double> lost;  // per episode: steps before the belief was first right
  std::vector<int> walk_states;
  struct WalkPose {
    int x, y, heading;
    map::Odometry odo;  // what the wheels measured for the motion that led here
  };
  std::vector<WalkPose> walk_poses;
  bool goal_unseen = false;  // this episode's picture matched no place
  std::uint64_t g_seq = 0;   // goals given, as goal_seq  // diagnose.walk_file: the true state of each step the history kept
  std::uint32_t successes = 0, node_reached = 0;
  std::uint64_t loop_steps = 0;
};

}  // namespace

Result<EvalResult> run_eval(const World& world, const EvalConfig& cfg, const Progress& progress) {
  if (cfg.kinematics.headings != 4 && cfg.kinematics.headings != 8) return make_error("headings must be 4 or 8", 2);
  KinematicsConfig kcfg = cfg.kinematics;
  kcfg.cell_m = world.cell_size;  // the wheels measure metres
  if (!Kinematics(world, kcfg).valid(world.start)) return make_error(fmt::format("the world's start heading {} is not one of {} headings", world.start.heading, cfg.kinematics.headings), 2);
  if ((cfg.true_chain || cfg.true_goal) && (!cfg.labelled_memory || cfg.oracle_memory))
    return make_error("diagnose.true_chain and diagnose.true_goal need labelled_memory=true (and no oracle_memory)", 2);
  if (cfg.true_chain && cfg.learn_in_episodes)
    return make_error("diagnose.true_chain needs learn_in_episodes=false (learning from percepts would undo the true chain)", 2);
  if ((!cfg.save_memory.empty() || !cfg.memory_from.empty()) && (cfg.oracle_memory || cfg.labelled_memory))
    return make_error("save_memory and memory_from need a real memory (not oracle_memory or labelled_memory)", 2);
  clustering::MemoryServiceConfig mcfg;
  mcfg.features = cfg.features;
  mcfg.clusterer = cfg.clusterer;
  mcfg.whiten = cfg.oracle_memory || cfg.labelled_memory ? clustering::WhitenConfig{} : cfg.whiten;
  mcfg.goal_match_max = cfg.oracle_memory || cfg.labelled_memory ? 0.0f : cfg.goal_match_max;
  auto made = clustering::MemoryService::make(mcfg);
  if (!made) return made.error();
  EvalRun run(world, cfg, kcfg, std::move(made).value());
  return run.run(progress);
}

}  // namespace engram::sim
