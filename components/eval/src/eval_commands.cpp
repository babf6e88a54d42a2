// engram-eval: the whole cognitive loop in one process against the
// simulator, scored with ground truth.
//   engram-eval --world FILE --clusterer touzet|kohonen|bsoc --nodes N --train-steps T
//               --goals G --seed S [--operator none|oracle] [--json] [--config F] [--set k=v]...
//   engram-eval sweep --world FILE [--clusterers a,b] [--nodes 64,256] [--train-steps 5000,...]
//               [--operators none,oracle] [--noise 0,4] [--drift 0,0.2] [--slip 0,0.05] [--jitter 0,0.1]
//               [--seeds 1,2,3] [--goals G] [--seed S] [--csv FILE] [--jobs J]
#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <atomic>
#include <random>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engram/clustering/whitener.hpp"
#include "engram/runtime/paths.hpp"
#include "engram/runtime/cli.hpp"
#include "engram/clustering/memory_service.hpp"
#include "engram/eval/evaluator.hpp"
#include "engram/planner/planner_config.hpp"
#include "engram/sim/sim_config.hpp"
#include "engram/sim/optimal_paths.hpp"
#include "engram/version.hpp"
#include "eval_commands.hpp"

using namespace engram;

namespace engram::sim_cli {
namespace {

ConfigSchema eval_schema() {
  ConfigSchema s;
  s.add_string("world", rt::data_file("config/worlds/default.yaml"), "world file");
  s.add_int("train_steps", 5000, 0, 100'000'000, "exploration steps before the goals");
  s.add_int("goals", 50, 0, 1'000'000, "goal episodes");
  s.add_int("seed", 1, 0, 2'000'000'000, "seed for everything random");
  s.add_string("operator", "none", "who answers help requests", {"none", "oracle"});
  s.add_bool("learn_in_episodes", true, "keep learning while seeking goals");
  s.add_double("step_limit", 4.0, 1.0, 100.0, "episode ends after this many times the optimal steps");
  s.add_bool("oracle_memory", false, "test aid: a perfect memory (node = true state) instead of the clusterer");
  s.add_bool("labelled_memory", false,
             "diagnostic: one prototype per true state from labelled views, matched by the features (a perfect clusterer)");
  s.add_bool("diagnose.true_chain", false,
             "diagnostic, with labelled_memory and learn_in_episodes=false: the chain learned from the true states, not the percepts");
  s.add_bool("diagnose.true_goal", false, "diagnostic, with labelled_memory: the goal image taken for the goal's true state");
  s.add_int("trace_goals", 0, 0, 1000000, "diagnostic: print every cycle of the first N goals to stderr");
  s.add_string("diagnose.walk_file", "",
               "diagnostic (with consolidation.history >= train_steps): write the training walk (action, true state, true x y heading, measured forward and turn, matches) to this file");
  s.add_string("save_memory", "", "a folder to write the memory and chain (or map) to at the end (memory.mem, chain.mem)");
  s.add_string("memory_from", "",
               "a folder save_memory wrote: start from that memory and chain (or map); with train_steps=0 no exploring at all "
               "(--memory-from DIR)");
  clustering::add_memory_schema(s);
  clustering::MemoryService::add_schema(s);
  sim::add_sim_schema(s);
  planner::add_policy_schema(s);
  planner::add_belief_schema(s);
  planner::add_map_schema(s);
  return s;
}

// Named flags are shorthands for config keys.
const std::vector<std::pair<std::string, std::string>> kFlags = {
    {"--world", "world"},           {"--clusterer", "memory.clusterer"}, {"--nodes", "memory.nodes"},
    {"--train-steps", "train_steps"}, {"--goals", "goals"},             {"--seed", "seed"},
    {"--operator", "operator"},     {"--memory-from", "memory_from"}};

struct Parsed {
  std::vector<std::string> args;  // for load_config_or_exit
  bool json = false;
};

Parsed translate(int argc, char** argv, int first) {
  Parsed p;
  p.args.push_back(argv[0]);
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      p.json = true;
      continue;
    }
    bool mapped = false;
    for (const auto& [flag, key] : kFlags) {
      if (a == flag) {
        if (i + 1 >= argc) {
          fmt::print(stderr, "engram-eval: {} needs a value\n", flag);
          std::exit(2);
        }
        p.args.push_back("--set");
        p.args.push_back(key + "=" + argv[++i]);
        mapped = true;
      }
    }
    if (!mapped) p.args.push_back(a);
  }
  return p;
}

// The config from what is left of the command line after a subcommand took
// its own flags (rest[0] is the program name).
Config config_from_rest(std::vector<std::string> rest, const char* name, const char* summary, Parsed* parsed = nullptr) {
  std::vector<char*> raw;
  for (auto& s : rest) raw.push_back(s.data());
  Parsed p = translate(static_cast<int>(raw.size()), raw.data(), 1);
  std::vector<char*> av;
  for (auto& a : p.args) av.push_back(a.data());
  Config c = load_config_or_exit(eval_schema(), static_cast<int>(av.size()), av.data(), name, summary);
  if (parsed) *parsed = std::move(p);
  return c;
}

sim::EvalConfig eval_config_from(const Config& c) {
  sim::EvalConfig e;
  e.clusterer = clustering::clusterer_config_from(c);
  e.features = clustering::feature_config_from(c);
  e.render = sim::render_config_from(c);
  e.kinematics = sim::kinematics_config_from(c);
  e.policy = planner::policy_config_from(c);
  e.max_successors = static_cast<std::uint32_t>(c.get_int("policy.max_successors"));
  e.train_steps = static_cast<std::uint32_t>(c.get_int("train_steps"));
  e.goals = static_cast<std::uint32_t>(c.get_int("goals"));
  e.seed = static_cast<std::uint64_t>(c.get_int("seed"));
  e.oracle = c.get_string("operator") == "oracle";
  e.learn_in_episodes = c.get_bool("learn_in_episodes");
  e.step_limit = c.get_double("step_limit");
  e.oracle_memory = c.get_bool("oracle_memory");
  e.labelled_memory = c.get_bool("labelled_memory");
  e.whiten = clustering::whiten_config_from(c);
  e.true_chain = c.get_bool("diagnose.true_chain");
  e.true_goal = c.get_bool("diagnose.true_goal");
  e.trace_goals = static_cast<std::uint32_t>(c.get_int("trace_goals"));
  e.walk_file = c.get_string("diagnose.walk_file");
  e.goal_match_max = static_cast<float>(c.get_double("memory.goal_match_max"));
  e.save_memory = c.get_string("save_memory");
  e.memory_from = c.get_string("memory_from");
  planner::belief_config_into(c, e.decision);
  planner::map_config_into(c, e.decision);
  e.clusterer.seed = e.seed;
  e.render.seed = e.seed;
  e.kinematics.seed = e.seed;
  return e;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

void print_table(const sim::EvalResult& r) {
  fmt::print(stderr, "\n{} | {} {} nodes ({} used) | {} training steps | {} goals | operator {}\n", r.world,
             r.clusterer, r.nodes, r.nodes_used, r.train_steps, r.goals, r.operator_kind);
  fmt::print(stderr, "  goals reached        {:6.1f} %   (goal node {:5.1f} %)\n", 100 * r.success_rate,
             100 * r.goal_node_rate);
  fmt::print(stderr, "  steps / optimal      mean {:.2f}  median {:.2f}\n", r.steps_ratio_mean, r.steps_ratio_median);
  std::string help;
  for (const auto& [k, v] : r.help_requests) help += fmt::format("{} {}  ", k, v);
  fmt::print(stderr, "  help requests        {}\n  overrides            {}\n", help, r.overrides);
  std::string ends;
  for (const auto& [k, v] : r.episode_ends) ends += fmt::format("{} {}  ", k, v);
  fmt::print(stderr, "  episodes ended       {}\n", ends);
  fmt::print(stderr, "  quantization error   {:.4f}   topographic error {:.4f}\n", r.quantization_error,
             r.topographic_error);
  fmt::print(stderr, "  coverage             {:.1f} % of the reachable states visited while training\n", 100 * r.coverage);
  fmt::print(stderr, "  place purity         {:.3f}   ({:.2f} nodes per place)\n", r.place_purity, r.nodes_per_place);
  if (r.whitened_at > 0) fmt::print(stderr, "  features whitened    at step {}{}\n", r.whitened_at, r.whitened_at > r.train_steps ? " (during the goals)" : "");
  fmt::print(stderr, "  goal recognised      {:.3f}   percept right {:.3f}, belief right {:.3f} (seek decisions)\n",
             r.goal_recognition, r.percept_accuracy, r.belief_accuracy);
  if (r.localise_steps >= 0)
    fmt::print(stderr, "  localised first      in {} steps from a random start (the first goal waited)\n", r.localise_steps);
  if (std::isfinite(r.lost_steps_p95))
    fmt::print(stderr, "  lost                 p50 {:.0f}, p95 {:.0f} steps from a random start before the belief is right "
               "({} episodes never)\n", r.lost_steps_p50, r.lost_steps_p95, r.never_localised);
  if (std::isfinite(r.success_recognised) && std::isfinite(r.success_unrecognised))
    fmt::print(stderr, "  by goal image        {:.1f} % of the recognised reached, {:.1f} % of the others\n", 100 * r.success_recognised,
               100 * r.success_unrecognised);
  else if (std::isfinite(r.success_recognised))
    fmt::print(stderr, "  by goal image        every one recognised\n");
  else if (std::isfinite(r.success_unrecognised))
    fmt::print(stderr, "  by goal image        none recognised\n");
  if (std::isfinite(r.success_unrecognised))
    fmt::print(stderr, "  not recognised       {} whose place has no node of its own, {} of them never seen\n",
               r.unrecognised_no_node, r.unrecognised_never_seen);
  if (r.unseen_goals > 0)
    fmt::print(stderr, "  never seen           {} goal pictures matched no place: {} found by searching, {} reached\n",
               r.unseen_goals, r.unseen_found, r.unseen_reached);
  fmt::print(stderr, "  speed                {:.0f} training steps/s, {:.0f} closed-loop steps/s\n",
             r.train_steps_per_second, r.steps_per_second);
}

}  // namespace

int run_one(int argc, char** argv) {
  Parsed p = translate(argc, argv, 1);
  std::vector<char*> av;
  for (auto& a : p.args) av.push_back(a.data());
  const Config cfg = load_config_or_exit(eval_schema(), static_cast<int>(av.size()), av.data(), "engram-eval",
                                         "evaluate the memory in simulation (see also: engram-eval sweep)");
  auto world = sim::load_world(cfg.get_string("world"));
  if (!world) {
    fmt::print(stderr, "engram-eval: {}\n", world.error().message);
    return 2;
  }
  const bool tty = isatty(STDERR_FILENO);
  auto progress = [tty](const char* phase, std::uint32_t done, std::uint32_t total) {
    if (!tty && done != total) return;
    const int width = 30, filled = total ? static_cast<int>(width * static_cast<double>(done) / total) : width;
    fmt::print(stderr, "\r{:<6} [{}{}] {}/{}", phase, std::string(static_cast<std::size_t>(filled), '#'),
               std::string(static_cast<std::size_t>(width - filled), '.'), done, total);
    if (done == total) fmt::print(stderr, "\n");
  };
  auto r = sim::run_eval(*world, eval_config_from(cfg), progress);
  if (!r) {
    fmt::print(stderr, "engram-eval: {}\n", r.error().message);
    return r.error().code;
  }
  print_table(*r);
  if (p.json) fmt::print("{}\n", r->json());
  return 0;
}

// engram-eval sweep's own options; the rest are the evaluator's.
struct SweepArgs {
  std::string clusterers = "touzet,kohonen,bsoc", nodes = "64,256", steps = "5000", operators = "none,oracle", csv;
  // The perception axes (empty: the configuration's value) and the seeds.
  std::string noises, drifts, slips, jitters, seeds;
  int jobs = 2;
  std::vector<std::string> rest;
};

SweepArgs parse_sweep_args(int argc, char** argv) {
  SweepArgs a;
  a.rest.push_back(argv[0]);
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    auto val = [&](std::string& out) {
      if (i + 1 >= argc) {
        fmt::print(stderr, "engram-eval sweep: {} needs a value\n", arg);
        std::exit(2);
      }
      out = argv[++i];
    };
    if (arg == "--clusterers") val(a.clusterers);
    else if (arg == "--nodes") val(a.nodes);
    else if (arg == "--train-steps") val(a.steps);
    else if (arg == "--operators") val(a.operators);
    else if (arg == "--noise") val(a.noises);
    else if (arg == "--drift") val(a.drifts);
    else if (arg == "--slip") val(a.slips);
    else if (arg == "--jitter") val(a.jitters);
    else if (arg == "--seeds") val(a.seeds);
    else if (arg == "--csv") val(a.csv);
    else if (arg == "--jobs") {
      std::string j;
      val(j);
      a.jobs = std::max(1, std::atoi(j.c_str()));
    } else a.rest.push_back(arg);
  }
  return a;
}

struct SweepJob {
  sim::EvalConfig cfg;
  std::string noise, drift, slip, jitter;
  Result<sim::EvalResult> result = make_error("not run");
};

// A perception axis: the values to set, or the configuration's own value once.
std::vector<std::string> sweep_axis(const Config& base, const std::string& list, const char* flag, const char* key) {
  std::vector<std::string> v;
  if (list.empty()) {
    v.push_back(fmt::format("{}", base.get_double(key)));
    return v;
  }
  for (const auto& x : split(list)) {
    char* e = nullptr;
    const double d = std::strtod(x.c_str(), &e);
    if (x.empty() || *e != '\0' || !std::isfinite(d)) {
      fmt::print(stderr, "engram-eval sweep: {}: '{}' is not a number\n", flag, x);
      std::exit(2);
    }
    v.push_back(x);
  }
  return v;
}

// Every combination of the axes, each an evaluator configuration.
std::vector<SweepJob> sweep_jobs(const SweepArgs& a, const Config& base, const Parsed& p) {
  const auto noise_v = sweep_axis(base, a.noises, "--noise", "render.noise"), drift_v = sweep_axis(base, a.drifts, "--drift", "render.drift"),
             slip_v = sweep_axis(base, a.slips, "--slip", "kinematics.slip"),
             jitter_v = sweep_axis(base, a.jitters, "--jitter", "kinematics.position_jitter");
  std::vector<std::string> seed_v = a.seeds.empty() ? std::vector<std::string>{std::to_string(base.get_int("seed"))} : split(a.seeds);
  std::vector<SweepJob> work;
  for (const auto& k : split(a.clusterers))
    for (const auto& n : split(a.nodes))
      for (const auto& t : split(a.steps))
        for (const auto& o : split(a.operators))
          for (const auto& nz : noise_v)
            for (const auto& dr : drift_v)
              for (const auto& sl : slip_v)
                for (const auto& ji : jitter_v)
                  for (const auto& sd : seed_v) {
                    std::vector<std::string> sets{"memory.clusterer=" + k, "memory.nodes=" + n, "train_steps=" + t, "operator=" + o,
                                                  "seed=" + sd};
                    if (!a.noises.empty()) sets.push_back("render.noise=" + nz);
                    if (!a.drifts.empty()) sets.push_back("render.drift=" + dr);
                    if (!a.slips.empty()) sets.push_back("kinematics.slip=" + sl);
                    if (!a.jitters.empty()) {
                      // Jitter j: the rest position's std-dev j of a cell and the
                      // heading's 30 j degrees (the defaults 0.1 and 3 together).
                      sets.push_back("kinematics.position_jitter=" + ji);
                      sets.push_back(fmt::format("kinematics.heading_jitter_deg={}", 30.0 * std::strtod(ji.c_str(), nullptr)));
                    }
                    std::vector<std::string> args = p.args;
                    for (auto& s : sets) {
                      args.push_back("--set");
                      args.push_back(s);
                    }
                    std::vector<char*> v;
                    for (auto& arg : args) v.push_back(arg.data());
                    Config c = load_config_or_exit(eval_schema(), static_cast<int>(v.size()), v.data(), "engram-eval sweep", "");
                    work.push_back(SweepJob{eval_config_from(c), nz, dr, sl, ji});
                  }
  return work;
}

// The jobs on `jobs` threads, with a progress line.
void run_sweep_jobs(const sim::World& world, std::vector<SweepJob>& work, int jobs) {
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex print;
  std::vector<std::thread> pool;
  for (int j = 0; j < jobs; ++j)
    pool.emplace_back([&] {
      for (std::size_t i; (i = next++) < work.size();) {
        work[i].result = sim::run_eval(world, work[i].cfg);
        std::lock_guard<std::mutex> lock(print);
        fmt::print(stderr, "\rsweep [{}/{}]", ++done, work.size());
      }
    });
  for (auto& t : pool) t.join();
  fmt::print(stderr, "\n");
}

// The table on stdout and, with --csv, the same rows in a file. The exit code.
int print_sweep(const std::vector<SweepJob>& work, const std::string& csv) {
  fmt::print("| world | clusterer | nodes | train steps | operator | noise | drift | slip | jitter | seed | goals reached | goal node | "
             "steps/optimal (mean, median) | help requests | overrides | QE | TE | closed-loop steps/s |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::ofstream out;
  if (!csv.empty()) {
    out.open(csv);
    if (!out) {
      fmt::print(stderr, "engram-eval sweep: cannot write {}\n", csv);
      return 2;
    }
    out << "world,clusterer,nodes,train_steps,operator,noise,drift,slip,jitter,goals,seed,success_rate,goal_node_rate,"
           "steps_ratio_mean,steps_ratio_median,help_no_path,help_over_estimate,help_ambiguous,overrides,quantization_error,"
           "topographic_error,train_steps_per_second,steps_per_second\n";
  }
  int failed = 0;
  for (const auto& j : work) {
    if (!j.result) {
      fmt::print(stderr, "engram-eval: {}\n", j.result.error().message);
      ++failed;
      continue;
    }
    const auto& r = j.result.value();
    auto help = [&](const char* k) { return r.help_requests.count(k) ? r.help_requests.at(k) : 0u; };
    const unsigned np = help("no_path"), oe = help("over_estimate"), am = help("ambiguous");
    fmt::print("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0f}% | {:.0f}% | {:.2f}, {:.2f} | {} no path, {} over estimate, {} ambiguous | "
               "{} | {:.3f} | {:.3f} | {:.0f} |\n",
               r.world, r.clusterer, r.nodes, r.train_steps, r.operator_kind, j.noise, j.drift, j.slip, j.jitter, r.seed,
               100 * r.success_rate, 100 * r.goal_node_rate, r.steps_ratio_mean, r.steps_ratio_median, np, oe, am, r.overrides,
               r.quantization_error, r.topographic_error, r.steps_per_second);
    if (out) {
      out << fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.world, r.clusterer, r.nodes,
                         r.train_steps, r.operator_kind, j.noise, j.drift, j.slip, j.jitter, r.goals, r.seed, r.success_rate,
                         r.goal_node_rate, r.steps_ratio_mean, r.steps_ratio_median, np, oe, am, r.overrides,
                         r.quantization_error, r.topographic_error, r.train_steps_per_second, r.steps_per_second);
    }
  }
  return failed ? 1 : 0;
}

int run_sweep(int argc, char** argv) {
  const SweepArgs a = parse_sweep_args(argc, argv);
  Parsed p;
  const Config base = config_from_rest(a.rest, "engram-eval sweep",
                                       "clusterers x node counts x training steps x operators x perception x seeds on one world, each a comma list: "
                                       "--clusterers touzet,kohonen,bsoc --nodes 64,256 --train-steps 5000 --operators none,oracle "
                                       "--noise 0,2,4,8 --drift 0,0.2,0.4 --slip 0,0.05,0.1 --jitter 0,0.1,0.2 (the rest position's "
                                       "std-dev in cells; the heading's is 30x it in degrees) --seeds 1,2,3; --csv FILE, --jobs J",
                                       &p);
  auto world = sim::load_world(base.get_string("world"));
  if (!world) {
    fmt::print(stderr, "engram-eval: {}\n", world.error().message);
    return 2;
  }
  if (base.get_string("sim.profile") == "ideal" && !(a.noises + a.drifts + a.slips + a.jitters).empty()) {
    fmt::print(stderr, "engram-eval sweep: --noise, --drift, --slip and --jitter need sim.profile=realistic (ideal sets them all to 0)\n");
    return 2;
  }
  std::vector<SweepJob> work = sweep_jobs(a, base, p);
  run_sweep_jobs(*world, work, a.jobs);
  return print_sweep(work, a.csv);
}


// engram-eval view --pose x,y,heading --out FILE.png [--world F]: the view
// the robot has at a pose, as a picture (a goal image for engram-console).
int run_view(int argc, char** argv) {
  std::string pose, out;
  std::vector<std::string> rest{argv[0]};
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--pose" || a == "--out") && i + 1 < argc) (a == "--pose" ? pose : out) = argv[++i];
    else rest.push_back(a);
  }
  const Config cfg = config_from_rest(rest, "engram-eval view", "save the view at --pose x,y,heading to --out FILE.png");
  sim::Pose at;
  if (pose.empty() || out.empty() || std::sscanf(pose.c_str(), "%d,%d,%d", &at.x, &at.y, &at.heading) != 3) {
    fmt::print(stderr, "engram-eval view: needs --pose x,y,heading and --out FILE.png\n");
    return 2;
  }
  auto world = sim::load_world(cfg.get_string("world"));
  if (!world) {
    fmt::print(stderr, "engram-eval: {}\n", world.error().message);
    return 2;
  }
  const int headings = static_cast<int>(cfg.get_int("kinematics.headings"));
  if (!world->free(at.x, at.y) || at.heading < 0 || at.heading >= headings) {
    fmt::print(stderr, "engram-eval view: ({}, {}, {}) is not a free cell and heading of {}\n", at.x, at.y, at.heading, world->file);
    return 2;
  }
  sim::Renderer r(*world, headings, sim::render_config_from(cfg));
  cv::Mat bgr;
  cv::cvtColor(r.render(at), bgr, cv::COLOR_RGB2BGR);
  if (!cv::imwrite(out, bgr)) {
    fmt::print(stderr, "engram-eval view: cannot write {}\n", out);
    return 1;
  }
  return 0;
}

// engram-eval separability [--world F] [--views K] [--whiten N]: how well the features
// tell places apart under the configured perception. For every reachable
// state it renders K realistic views (jittered pose, noise, drift at spread
// frames) and reports, over states, the distance between two views of the
// same state against the distance from a view to the nearest view of another
// state. A memory can only separate places whose ratio is well below 1.
// With --whiten N the views are first mapped as the memory maps them once
// it has seen N spin-away-and-back pairs (memory.whiten_pairs).
// --whiten N: the features mapped as the memory maps them once whitened,
// from N pairs of two views of one state (states drawn at random; views 1
// and 2, never the query), as a spin away and back gives them. n_pairs
// becomes 0 when there is nothing to whiten.
void whiten_views(const Config& cfg, std::vector<float>& v, std::size_t n_states, std::size_t Ks, std::size_t D, int& n_pairs,
                  std::mt19937_64& rng) {
  clustering::WhitenConfig wc = clustering::whiten_config_from(cfg);
  wc.pairs = static_cast<std::uint32_t>(n_pairs);
  clustering::Whitener wh(static_cast<int>(D), wc);
  std::vector<float> spare(D, 0.0f);
  std::uniform_int_distribution<std::size_t> any(0, n_states - 1);
  bool done = false;
  while (!done) {
    const std::size_t s = any(rng);
    (void)wh.observe(&v[(s * Ks + 1) * D], 0);
    (void)wh.observe(spare.data(), 1);
    done = wh.observe(&v[(s * Ks + 2) * D], -1);
  }
  // With exact repeats the pairs do not differ and the memory makes no
  // map either: measured unwhitened, as it would match.
  if (auto st = wh.estimate(); !st) {
    fmt::print("  not whitened: {}\n", st.error().message);
    n_pairs = 0;
  } else {
    for (std::size_t i = 0; i < n_states * Ks; ++i) wh.apply_in_place(&v[i * D]);
  }
}

// Each state's view 0 against every prototype: its own, and the nearest other.
struct SepStats {
  std::vector<double> same, other, ratio;
  std::size_t wrong = 0, wrong_near = 0, twins = 0;
  double nameable = 0;  // sum over states of 1 / (states that look exactly like it, itself included)
};

SepStats separability_stats(const std::vector<float>& v, const std::vector<float>& proto, const std::vector<sim::Pose>& states,
                            std::size_t Ks, std::size_t D, const clustering::Alignment& align, sim::OptimalPaths& op) {
  // Matched as the memory matches: the least distance over the sideways
  // shifts memory.max_shift allows (the query shifted, edges repeated).
  std::vector<float> shifted(D);
  auto dist = [&](std::size_t q, std::size_t p) {
    double best = std::numeric_limits<double>::infinity();
    for (int s = -align.max_shift; s <= align.max_shift; ++s) {
      const float* x = &v[q * Ks * D];
      if (s != 0) {
        clustering::shift_columns(align, x, s, shifted.data());
        x = shifted.data();
      }
      double sum = 0;
      for (std::size_t i = 0; i < D; ++i) {
        const double d = x[i] - proto[p * D + i];
        sum += d * d;
      }
      best = std::min(best, sum);
    }
    return std::sqrt(best);
  };
  SepStats st;
  auto& [same, other, ratio, wrong, wrong_near, twins, nameable] = st;
  for (std::size_t s = 0; s < states.size(); ++s) {
    const double d_same = dist(s, s);
    double d_other = 1e300;
    std::size_t nearest = s, alike = 1;
    for (std::size_t t = 0; t < states.size(); ++t)
      if (t != s) {
        const double dd = dist(s, t);
        alike += dd < 1e-4;
        if (dd < d_other) {
          d_other = dd;
          nearest = t;
        }
      }
    nameable += 1.0 / static_cast<double>(alike);
    same.push_back(d_same);
    other.push_back(d_other);
    twins += alike > 1;  // another place looks exactly alike: no single view tells them apart
    ratio.push_back(d_same / std::max(1e-12, d_other));
    if (d_other < d_same) {
      ++wrong;
      // A look-alike within one action (a neighbour on the map) is a local
      // confusion the chain's prediction can resolve; a far one is not.
      wrong_near += op.distance(states[s], states[nearest]) <= 1 || op.distance(states[nearest], states[s]) <= 1;
    }
  }
  return st;
}

void print_separability(const sim::World& world, std::size_t n_states, int K, const std::string& tag, int max_shift, int n_pairs,
                        SepStats st) {
  auto& [same, other, ratio, wrong, wrong_near, twins, nameable] = st;
  auto pct = [](std::vector<double> x, double q) {
    std::sort(x.begin(), x.end());
    return x.empty() ? 0.0 : x[std::min(x.size() - 1, static_cast<std::size_t>(q * static_cast<double>(x.size())))];
  };
  fmt::print("{}: {} states, prototype = mean of {} views, features {}, max_shift {}, whitened from {} pairs\n", world.name,
             n_states, K - 1, tag, max_shift, n_pairs);
  fmt::print("  to own prototype      p10 {:8.3f}  p50 {:8.3f}  p90 {:8.3f}\n", pct(same, 0.1), pct(same, 0.5), pct(same, 0.9));
  fmt::print("  to nearest other one  p10 {:8.3f}  p50 {:8.3f}  p90 {:8.3f}\n", pct(other, 0.1), pct(other, 0.5), pct(other, 0.9));
  fmt::print("  nearest prototype is another state's: {:.1f}% ({:.1f}% one action away), ratio p50 {:.3f} p90 {:.3f}\n",
             100.0 * static_cast<double>(wrong) / static_cast<double>(n_states),
             100.0 * static_cast<double>(wrong_near) / static_cast<double>(n_states), pct(ratio, 0.5), pct(ratio, 0.9));
  // With exact views (sim.profile=ideal) this bounds what a single goal
  // image can name: a twin's goal is reached only by luck.
  fmt::print("  another state's prototype is identical (distance < 1e-4): {:.1f}%\n",
             100.0 * static_cast<double>(twins) / static_cast<double>(n_states));
  // Of m states that look exactly alike, a goal image names the right one
  // one time in m at best, whatever the memory: the most goals (drawn
  // uniformly, as engram-eval draws them) that any memory of these features
  // can recognise.
  fmt::print("  a goal image can name its own state for at most {:.1f}% of goals (1 in m of m identical states)\n",
             100.0 * nameable / static_cast<double>(std::max<std::size_t>(1, n_states)));
}

int run_separability(int argc, char** argv) {
  std::string views_s = "5", whiten_s = "0";
  std::vector<std::string> rest{argv[0]};
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--views" && i + 1 < argc) views_s = argv[++i];
    else if (a == "--whiten" && i + 1 < argc) whiten_s = argv[++i];
    else rest.push_back(a);
  }
  const Config cfg = config_from_rest(rest, "engram-eval separability", "same-place vs nearest-other-place feature distances");
  auto world = sim::load_world(cfg.get_string("world"));
  if (!world) {
    fmt::print(stderr, "engram-eval: {}\n", world.error().message);
    return 2;
  }
  const int K = std::max(2, std::atoi(views_s.c_str()));
  sim::KinematicsConfig kc = sim::kinematics_config_from(cfg);
  sim::Kinematics kin(*world, kc);
  sim::Renderer r(*world, kc.headings, sim::render_config_from(cfg));
  clustering::FeatureExtractor fx(clustering::feature_config_from(cfg));
  sim::OptimalPaths op(*world, kin);
  const auto states = op.reachable_from(world->start);
  const auto D = static_cast<std::size_t>(fx.dims());
  std::vector<float> v(states.size() * static_cast<std::size_t>(K) * D);
  std::mt19937_64 rng(7);
  for (std::size_t s = 0; s < states.size(); ++s)
    for (int k = 0; k < K; ++k) {
      const std::uint64_t frame = rng() % 100000;
      (void)fx.extract(r.render(kin.jitter(states[s]), frame), &v[(s * static_cast<std::size_t>(K) + static_cast<std::size_t>(k)) * D]);
    }
  const std::size_t Ks = static_cast<std::size_t>(K);
  char* whiten_end = nullptr;
  const long whiten_l = std::strtol(whiten_s.c_str(), &whiten_end, 10);
  if (whiten_s.empty() || *whiten_end != '\0' || whiten_l < 0 || whiten_l > 100000) {
    fmt::print(stderr, "engram-eval separability: --whiten: '{}' is not a number of pairs in [0, 100000]\n", whiten_s);
    return 2;
  }
  int n_pairs = static_cast<int>(whiten_l);
  if (n_pairs > 0 && K < 3) {
    fmt::print(stderr, "engram-eval separability: --whiten needs --views 3 or more\n");
    return 2;
  }
  if (n_pairs > 0) whiten_views(cfg, v, states.size(), Ks, D, n_pairs, rng);
  // Each state's prototype: the mean of its views 1..K-1 (what a memory
  // that averaged them would hold); the query: view 0.
  std::vector<float> proto(states.size() * D, 0.0f);
  for (std::size_t s = 0; s < states.size(); ++s)
    for (std::size_t k = 1; k < Ks; ++k)
      for (std::size_t i = 0; i < D; ++i) proto[s * D + i] += v[(s * Ks + k) * D + i] / static_cast<float>(Ks - 1);
  const clustering::Alignment align = clustering::clusterer_config_from(cfg).alignment;
  SepStats st = separability_stats(v, proto, states, Ks, D, align, op);
  print_separability(*world, states.size(), K, fx.tag(), align.max_shift, n_pairs, std::move(st));
  return 0;
}

}  // namespace engram::sim_cli
