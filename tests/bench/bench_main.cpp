// engram-bench SUBCOMMAND [--key value]...: each prints one JSON object on
// stdout (progress on stderr).
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>
#include <stdexcept>

#include "bench_common.hpp"
#include "engram/version.hpp"
#include "engram/runtime/rt_setup.hpp"

namespace engram::bench {

Args::Args(int argc, char** argv, int first, std::vector<std::string> known) {
  known.push_back("fifo");
  for (int i = first; i < argc; ++i) {
    std::string k = argv[i];
    if (k.rfind("--", 0) != 0 || i + 1 >= argc) {
      fmt::print(stderr, "engram-bench: expected --key value, got '{}'\n", k);
      std::exit(2);
    }
    k = k.substr(2);
    if (std::find(known.begin(), known.end(), k) == known.end()) {
      fmt::print(stderr, "engram-bench: unknown option --{}\n", k);
      std::exit(2);
    }
    v_[k] = argv[++i];
  }
}
std::string Args::str(const std::string& k, const std::string& def) const {
  auto it = v_.find(k);
  return it == v_.end() ? def : it->second;
}
long long Args::num(const std::string& k, long long def) const {
  auto it = v_.find(k);
  if (it == v_.end()) return def;
  try {
    return std::stoll(it->second);
  } catch (const std::exception&) {
    fmt::print(stderr, "engram-bench: --{} expects an integer, got '{}'\n", k, it->second);
    std::exit(2);
  }
}
double Args::real(const std::string& k, double def) const {
  auto it = v_.find(k);
  if (it == v_.end()) return def;
  try {
    return std::stod(it->second);
  } catch (const std::exception&) {
    fmt::print(stderr, "engram-bench: --{} expects a number, got '{}'\n", k, it->second);
    std::exit(2);
  }
}

Summary summarize(std::vector<double> v) {
  Summary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto q = [&](double p) { return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))]; };
  s.p50 = q(0.5);
  s.p99 = q(0.99);
  s.p999 = q(0.999);
  s.max = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

void apply_fifo(const Args& a) {
  rt::RtSettings s;
  s.fifo_priority = static_cast<int>(a.num("fifo", 0));
  s.lock_memory = s.fifo_priority > 0;
  rt::apply_rt_settings(s, "engram-bench");
}

}  // namespace engram::bench

namespace {
void usage(FILE* f) {
  fmt::print(f,
             "Usage: engram-bench SUBCOMMAND [--key value]...   (every subcommand takes --fifo PRIO)\n"
             "  dds-raw  --bytes N --count K     raw Fast DDS ping-pong between two processes\n"
             "  dds-hop  --bytes N --count K [--secure DIR]   the same through the runtime's Writer/Reader and queue\n"
             "           (--secure: with DDS Security, identity bench in DIR from deploy/make-certs.sh)\n"
             "  loop     --period-us P --seconds S   PeriodicLoop wake-up latency\n"
             "  spsc     [--count N]              SpscQueue throughput and round trip\n"
             "  som      --clusterer touzet|kohonen|bsoc --nodes N --dims D --updates K\n"
             "  plan     --nodes N --actions A    Dijkstra over a random chain\n"
             "  constant-time [--map K]           the shipped cycle's cost after 1k vs 100k steps\n"
             "  cycle    [--nodes N] [--clusterer K] [--steps S] [--map none|experience|lattice] [--map-capacity N]\n"
             "           the whole decision cycle (features, learn, belief, plan, map), early vs late\n"
             "  render   [--world F] [--width W --height H] [--frames N]   simulator frames per second\n"
             "  e2e      [--seconds N] [--load none|cpu2] [--fifo P]   the robot pipeline's end-to-end and per-hop latency\n"
             "           (runs tests/bench/e2e.sh, with cyclictest and raw DDS hops alongside)\n");
}
}  // namespace

int main(int argc, char** argv) {
  using namespace engram::bench;
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  if (cmd == "e2e") {
    // Orchestrates processes (launch, stress-ng, cyclictest, console): a script.
    const std::string script = std::string(engram::kSourceDir) + "/tests/bench/e2e.sh";
    const std::string bin = argv[0];
    const std::string build = bin.substr(0, bin.rfind('/')) + "/..";
    std::vector<char*> args{const_cast<char*>("bash"), const_cast<char*>(script.c_str())};
    for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
    args.push_back(const_cast<char*>("--build"));
    args.push_back(const_cast<char*>(build.c_str()));
    args.push_back(nullptr);
    execvp("bash", args.data());
    fmt::print(stderr, "engram-bench: cannot run {}: {}\n", script, std::strerror(errno));
    return 1;
  }
  if (cmd == "dds-raw" || cmd == "dds-hop") {
    return bench_dds(cmd, Args(argc, argv, 2, {"bytes", "count", "role", "domain", "secure"}), argv[0]);
  }
  if (cmd == "loop") return bench_loop(Args(argc, argv, 2, {"period-us", "seconds"}));
  if (cmd == "spsc") return bench_spsc(Args(argc, argv, 2, {"count"}));
#ifdef ENGRAM_BENCH_CORE
  if (cmd == "som") return bench_som(Args(argc, argv, 2, {"clusterer", "nodes", "dims", "updates", "seed"}));
  if (cmd == "plan") return bench_plan(Args(argc, argv, 2, {"nodes", "actions", "count", "seed", "rule", "per-goal", "sweeps", "learn"}));
  if (cmd == "constant-time") return bench_constant_time(Args(argc, argv, 2, {"nodes", "clusterer", "steps", "world", "features", "plan", "sweep-work", "map", "map-capacity", "map-hypotheses"}));
  if (cmd == "cycle") return bench_cycle(Args(argc, argv, 2, {"nodes", "clusterer", "steps", "world", "features", "plan", "sweep-work", "map", "map-capacity", "map-hypotheses"}));
  if (cmd == "render") return bench_render(Args(argc, argv, 2, {"world", "width", "height", "frames"}));
#endif
  fmt::print(stderr, "engram-bench: unknown subcommand '{}'\n", cmd);
  usage(stderr);
  return 2;
}
