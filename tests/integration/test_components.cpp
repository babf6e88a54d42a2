// Components: the camera's errors for a missing device or file, and
// malformed samples (wrong frame size, unknown action, node id out of
// range) counted and dropped while the pipeline goes on.
#include <gtest/gtest.h>

#include "../support/run_command.hpp"
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <map>
#include <sstream>
#include <atomic>
#include <chrono>
#include <thread>

#include "engram/runtime/dds.hpp"
#include "engram/runtime/dds_env.hpp"
#include "engram/version.hpp"
#include "engram/runtime/topics.hpp"

using namespace engram;
using namespace engram::rt;
namespace m = engram::msg;

namespace {
const std::string kBin = ENGRAM_BIN_DIR;

auto run = engram::test::run_command;

// ctest runs these tests two at a time, each in its own process: every test
// that joins a DDS network has a domain of its own (201-208), so that no two
// see each other. The shell tests that use 204-231 run alone (RUN_SERIAL).
constexpr int kCapacityDomain = 206;
constexpr int kFolderDomain = 207;
constexpr int kMalformedDomain = 208;

pid_t spawn(const std::vector<std::string>& args, int domain) {
  const pid_t pid = fork();
  if (pid == 0) {
    setenv("ENGRAM_DOMAIN", std::to_string(domain).c_str(), 1);
    std::vector<char*> av;
    for (auto& a : args) av.push_back(const_cast<char*>(a.c_str()));
    av.push_back(nullptr);
    freopen("/dev/null", "w", stdout);
    execv(av[0], av.data());
    _exit(127);
  }
  return pid;
}

template <typename W>
bool matched(W& w) {
  for (int i = 0; i < 500 && w.matched() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return w.matched() > 0;
}

// The newest health of a component with at least `min_cycles` cycles.
m::Health health_of(Reader<m::Health>& r, std::uint64_t min_cycles = 0) {
  for (int i = 0; i < 60; ++i) {
    r.wait(100'000'000);
    r.read_latest();
    if (r.read_latest() != ReadStatus::NoData && r.latest().cycles() >= min_cycles) return r.latest();
  }
  return r.latest();
}
}  // namespace

TEST(Camera, MissingFileIsAClearErrorAndExitsNonZero) {
  auto r = run(kBin + "/engram-camera --set camera.source=file:/nonexistent/video.mp4 --set dds.domain=201");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("/nonexistent/video.mp4 does not exist"), std::string::npos) << r.out;
}

TEST(Camera, MissingDeviceIsRetriedThenAClearError) {
  auto r = run(kBin + "/engram-camera --set camera.source=v4l2:/dev/video99 --set camera.retry_s=0.6 --set dds.domain=202");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("retrying"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("camera device /dev/video99 does not exist"), std::string::npos) << r.out;
}

TEST(Camera, UnknownSourceIsAConfigError) {
  auto r = run(kBin + "/engram-camera --set camera.source=webcam --set dds.domain=203");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("camera.source 'webcam'"), std::string::npos) << r.out;
}

TEST(Console, UnknownActionOrUnreadableImageExitsTwo) {
  auto r = run(kBin + "/engram-console override jump");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("unknown action 'jump'"), std::string::npos) << r.out;
  r = run(kBin + "/engram-console goal --image /nonexistent/photo.png");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/nonexistent/photo.png cannot be read"), std::string::npos) << r.out;
  r = run(kBin + "/engram-console mode fly");
  EXPECT_EQ(r.code, 2) << r.out;
  r = run(kBin + "/engram-console frobnicate");
  EXPECT_EQ(r.code, 2) << r.out;
  // status with nothing running: every component is missing, exit 1.
  r = run(kBin + "/engram-console status --timeout 0.5 --domain 204");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("MISSING"), std::string::npos) << r.out;
}

// Numbers on the command line and in ENGRAM_DOMAIN are checked before the
// console joins the network: a bad one exits 2 naming the option (it used
// to abort on an exception, and a bad domain silently became domain 0).
TEST(Console, BadNumbersExitTwoNamingTheOption) {
  auto r = run(kBin + "/engram-console drive forward --seconds abc");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--seconds needs"), std::string::npos) << r.out;
  r = run(kBin + "/engram-console drive forward --rate 0");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--rate needs"), std::string::npos) << r.out;
  r = run(kBin + "/engram-console status --timeout -1");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--timeout needs"), std::string::npos) << r.out;
  for (const char* d : {"x", "300", "1.5", ""}) {
    r = run(kBin + "/engram-console status --domain '" + d + "'");
    EXPECT_EQ(r.code, 2) << d << ": " << r.out;
    EXPECT_NE(r.out.find("--domain needs a DDS domain id"), std::string::npos) << r.out;
  }
  r = run("ENGRAM_DOMAIN=7x " + kBin + "/engram-console status");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("ENGRAM_DOMAIN must be a DDS domain id from 0 to 232, got '7x'"), std::string::npos) << r.out;
}

// The DDS environment is read in one place (rt::read_dds_env) with one
// rule: every program refuses a bad ENGRAM_DOMAIN or an empty
// ENGRAM_DDS_PROFILE with exit 2 and the same message, before DDS starts.
TEST(Programs, EveryProgramRefusesABadDdsEnvironmentTheSameWay) {
  for (const std::string p : {"camera", "clustering", "planner", "actuator", "web", "demo-operator", "ros2-bridge", "record --out /dev/null",
                              "console status"}) {
    for (const std::string d : {"x", "300", "1.5", "-1"}) {
      auto r = run("ENGRAM_DOMAIN=" + d + " " + kBin + "/engram-" + p);
      EXPECT_EQ(r.code, 2) << p << " " << d << ": " << r.out;
      EXPECT_NE(r.out.find("ENGRAM_DOMAIN must be a DDS domain id from 0 to 232, got '" + d + "'"), std::string::npos)
          << p << ": " << r.out;
    }
    auto r = run("ENGRAM_DDS_PROFILE= " + kBin + "/engram-" + p);
    EXPECT_EQ(r.code, 2) << p << ": " << r.out;
    EXPECT_NE(r.out.find("ENGRAM_DDS_PROFILE is set but empty"), std::string::npos) << p << ": " << r.out;
  }
}

// locate: a node that is not a number is refused before joining the
// network; a node the memory does not have (its size comes with every
// percept) is refused with exit 2 and says how many nodes there are.
TEST(Console, LocateWithAnUnknownNodeExitsTwo) {
  auto r = run(kBin + "/engram-console locate --node seven");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("node number"), std::string::npos) << r.out;
  const int domain = 205;
  auto part = Participant::create(std::string(kSourceDir) + "/config/dds/local.xml", "engram_local", "test", domain, {},
                                 rt::own_robot_name(rt::dds_env_or_exit("test")));
  ASSERT_TRUE(part) << part.error().message;
  Writer<m::Percept> percepts;
  ASSERT_TRUE(percepts.open(*part, rt::topics::kPercept));
  std::atomic<bool> stop{false};
  std::thread feed([&] {
    m::Percept p;
    p.node(1);
    p.node_count(5);
    for (std::uint64_t k = 1; !stop; ++k) {
      p.frame_seq(k);
      percepts.write(p);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  r = run(kBin + "/engram-console locate --node 9 --domain " + std::to_string(domain));
  stop = true;
  feed.join();
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("node 9 is unknown: the memory has 5 nodes"), std::string::npos) << r.out;
}

// The photos world's walls are files: a missing one is a clear error, exit 2.
TEST(Eval, WorldWithAMissingPhotoExitsTwoNamingTheFile) {
  const std::string dir = "/tmp/engram-test-world-" + std::to_string(getpid());
  ASSERT_EQ(run("mkdir -p " + dir).code, 0);
  ASSERT_EQ(run("printf 'map: |\\n  ####\\n  #..#\\n  ####\\ntextures:\\n  \"#\": {image: gone/wall.jpg}\\nstart: {x: 1, y: 1}\\n' > " +
                dir + "/w.yaml").code, 0);
  auto r = run(kBin + "/engram-eval --world " + dir + "/w.yaml --train-steps 10 --goals 1");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(dir + "/gone/wall.jpg"), std::string::npos) << r.out;
  ASSERT_EQ(run("printf 'not an image' > " + dir + "/bad.jpg").code, 0);
  ASSERT_EQ(run("printf 'map: |\\n  ####\\n  #..#\\n  ####\\ntextures:\\n  \"#\": {image: bad.jpg}\\nstart: {x: 1, y: 1}\\n' > " +
                dir + "/w2.yaml").code, 0);
  r = run(kBin + "/engram-eval --world " + dir + "/w2.yaml --train-steps 10 --goals 1");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("bad.jpg is not a readable image"), std::string::npos) << r.out;
  (void)run("rm -rf " + dir);
}

// engram-eval sweep over perception settings and seeds: one CSV row per
// combination, carrying its settings, and each setting reaches its run (the
// runs are deterministic, so two that differ only in noise differ in their
// quantisation error only if the noise was set). A value that is not a
// number, or a perception axis with the ideal profile, is refused (exit 2).
TEST(Eval, SweepCrossesPerceptionSettingsAndSeeds) {
  const std::string csv = "/tmp/engram-test-sweep-" + std::to_string(getpid()) + ".csv";
  auto r = run(kBin + "/engram-eval sweep --clusterers bsoc --nodes 64 --train-steps 60 --operators none --set goals=1 "
               "--noise 0,8 --jitter 0.2 --seeds 1,2 --csv " + csv);
  ASSERT_EQ(r.code, 0) << r.out;
  auto f = run("cat " + csv);
  std::istringstream lines(f.out);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("world,clusterer,nodes,train_steps,operator,noise,drift,slip,jitter,goals,seed,success_rate", 0), 0u) << line;
  std::map<std::pair<std::string, std::string>, double> qe;  // (noise, seed) -> quantisation error
  int rows = 0;
  while (std::getline(lines, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    ASSERT_GE(c.size(), 20u) << line;
    EXPECT_EQ(c[8], "0.2") << line;
    qe[{c[5], c[10]}] = std::atof(c[19].c_str());
    ++rows;
  }
  EXPECT_EQ(rows, 4);
  ASSERT_EQ(qe.size(), 4u);
  for (const std::string seed : {"1", "2"}) {
    const double noisy = qe[std::make_pair(std::string("8"), seed)], clean = qe[std::make_pair(std::string("0"), seed)];
    EXPECT_NE(noisy, clean) << "seed " << seed << ": the same run twice, --noise did not reach it";
  }
  r = run(kBin + "/engram-eval sweep --noise 4,x");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--noise: 'x' is not a number"), std::string::npos) << r.out;
  r = run(kBin + "/engram-eval sweep --drift 0.4 --set sim.profile=ideal");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("need sim.profile=realistic"), std::string::npos) << r.out;
  (void)run("rm -f " + csv);
}

// separability's twin line: a world whose two ends look exactly alike (a
// plain corridor, mirror-symmetric) has identical views at distinct
// states; the default world, whose walls vary from cell to cell, has none.
TEST(Eval, SeparabilityCountsPlacesThatLookExactlyAlike) {
  const std::string dir = "/tmp/engram-test-twins-" + std::to_string(getpid());
  ASSERT_EQ(run("mkdir -p " + dir).code, 0);
  ASSERT_EQ(run("printf 'map: |\\n  #######\\n  #.....#\\n  #######\\nstart: {x: 1, y: 1}\\n' > " + dir + "/w.yaml").code, 0);
  auto twins_of = [](const std::string& out) {
    const std::string label = "is identical (distance < 1e-4): ";
    const auto at = out.find(label);
    return at == std::string::npos ? -1.0 : std::atof(out.c_str() + at + label.size());
  };
  auto nameable_of = [](const std::string& out) {
    const std::string label = "can name its own state for at most ";
    const auto at = out.find(label);
    return at == std::string::npos ? -1.0 : std::atof(out.c_str() + at + label.size());
  };
  auto r = run(kBin + "/engram-eval separability --world " + dir + "/w.yaml --set sim.profile=ideal");
  ASSERT_EQ(r.code, 0) << r.out;
  const double twins = twins_of(r.out), nameable = nameable_of(r.out);
  EXPECT_GT(twins, 10.0) << r.out;
  // Each twin is one of m >= 2 alike, named 1 time in m: it loses between
  // half and all of its share.
  EXPECT_GT(nameable, 100.0 - twins) << r.out;
  EXPECT_LE(nameable, 100.0 - twins / 2 + 0.1) << r.out;
  r = run(kBin + "/engram-eval separability --world " + std::string(kSourceDir) + "/config/worlds/default.yaml --set sim.profile=ideal");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(twins_of(r.out), 0.0) << r.out;
  EXPECT_EQ(nameable_of(r.out), 100.0) << r.out;
  (void)run("rm -rf " + dir);
}

// separability --whiten N measures the features as the memory matches them
// once whitened: the map made from N pairs of views of one state, under
// realistic perception; with exact repeats the pairs do not differ, so it
// says the views stay unwhitened, as the memory's would.
TEST(Eval, SeparabilityWhitensAsTheMemoryDoes) {
  const std::string world = " --world " + std::string(kSourceDir) + "/config/worlds/default.yaml";
  auto wrong_of = [](const std::string& out) {
    const std::string label = "nearest prototype is another state's: ";
    const auto at = out.find(label);
    return at == std::string::npos ? -1.0 : std::atof(out.c_str() + at + label.size());
  };
  auto plain = run(kBin + "/engram-eval separability" + world);
  auto white = run(kBin + "/engram-eval separability --whiten 250" + world);
  ASSERT_EQ(plain.code, 0) << plain.out;
  ASSERT_EQ(white.code, 0) << white.out;
  EXPECT_NE(white.out.find("whitened from 250 pairs"), std::string::npos) << white.out;
  EXPECT_EQ(white.out.find("not whitened"), std::string::npos) << white.out;
  // The map changes which prototype is nearest for some views.
  EXPECT_GE(wrong_of(plain.out), 0.0) << plain.out;
  EXPECT_GE(wrong_of(white.out), 0.0) << white.out;
  EXPECT_NE(wrong_of(plain.out), wrong_of(white.out)) << plain.out << white.out;
  auto ideal = run(kBin + "/engram-eval separability --whiten 50 --set sim.profile=ideal" + world);
  ASSERT_EQ(ideal.code, 0) << ideal.out;
  EXPECT_NE(ideal.out.find("not whitened: the whitening's pairs show no variation"), std::string::npos) << ideal.out;
  auto bad = run(kBin + "/engram-eval separability --whiten x" + world);
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("--whiten: 'x' is not a number of pairs"), std::string::npos) << bad.out;
  auto few = run(kBin + "/engram-eval separability --whiten 10 --views 2" + world);
  EXPECT_EQ(few.code, 2) << few.out;
  EXPECT_NE(few.out.find("--whiten needs --views 3 or more"), std::string::npos) << few.out;
}

// One memory, one capacity: a planner whose memory.nodes differs from the
// clustering's (memory/info) says so and exits 1, rather than plan on ids
// it cannot hold.
TEST(Planner, AMemoryOfAnotherCapacityIsRefused) {
  const std::string d = std::to_string(kCapacityDomain);
  auto r = run("timeout -s TERM 12 " + kBin + "/engram-clustering --set memory.nodes=512 --set health.period_s=0.2 --set dds.domain=" +
               d + " > /dev/null 2>&1 & C=$!; timeout -s TERM 10 " + kBin + "/engram-planner --set dds.domain=" + d +
               " --set memory.nodes=1024 2>&1; echo exit=$?; kill -TERM $C; wait $C");
  EXPECT_NE(r.out.find("exit=1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the memory holds up to 512 nodes, but this planner's memory.nodes is 1024"), std::string::npos) << r.out;
}

// The frames themselves are checked in process (CameraSources.* in test_camera.cpp).
TEST(Camera, FolderOfImagesRunsAndStopsCleanly) {
  const std::string dir = ::testing::TempDir() + "engram_frames_" + std::to_string(getpid());
  ASSERT_EQ(run("mkdir -p " + dir).code, 0);
  ASSERT_EQ(run(kBin + "/engram-eval view --pose 1,1,0 --out " + dir + "/a.png").code, 0);
  ASSERT_EQ(run(kBin + "/engram-eval view --pose 2,2,3 --out " + dir + "/b.png").code, 0);
  // Runs until stopped: give it a second, then SIGTERM (timeout), and see it stop cleanly.
  auto r = run("timeout --preserve-status -s TERM 1.5 " + kBin + "/engram-camera --set camera.source=file:" + dir +
               " --set dds.domain=" + std::to_string(kFolderDomain) + "; echo exit=$?");
  EXPECT_NE(r.out.find("exit=0"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("failed"), std::string::npos) << r.out;
  (void)run("rm -rf " + dir);
}

TEST(Components, MalformedSamplesAreCountedAndDroppedAndThePipelineGoesOn) {
  const int domain = kMalformedDomain;
  const std::string world = std::string(kSourceDir) + "/config/worlds/default.yaml";
  std::vector<pid_t> kids{
      spawn({kBin + "/engram-clustering", "--set", "loop.period_us=5000", "--set", "health.period_s=0.2"}, domain),
      spawn({kBin + "/engram-planner", "--set", "loop.period_us=10000", "--set", "health.period_s=0.2",
             "--set", "planner.mode=teleop"}, domain),
      spawn({kBin + "/engram-actuator", "--set", "health.period_s=0.2", "--set", "actuator.world=" + world}, domain)};

  auto part = Participant::create(std::string(kSourceDir) + "/config/dds/local.xml", "engram_local", "test", domain, {},
                                 rt::own_robot_name(rt::dds_env_or_exit("test")));
  ASSERT_TRUE(part) << part.error().message;
  Writer<m::Frame> frames;
  Writer<m::ActionCommand> commands;
  Writer<m::Percept> percepts;
  Writer<m::NodeMerge> merges;
  Reader<m::Health> h_clustering, h_planner, h_actuator;
  Reader<m::ActuatorState> states;
  Reader<m::HelpRequest> helps;
  ASSERT_TRUE(frames.open(*part, rt::topics::kFrame));
  ASSERT_TRUE(commands.open(*part, rt::topics::kCommand));
  ASSERT_TRUE(percepts.open(*part, rt::topics::kPercept));
  ASSERT_TRUE(merges.open(*part, rt::topics::kMerge));
  ASSERT_TRUE(h_clustering.open(*part, "health/clustering", QosPreset::Status, Delivery::Latest));
  ASSERT_TRUE(h_planner.open(*part, "health/planner", QosPreset::Status, Delivery::Latest));
  ASSERT_TRUE(h_actuator.open(*part, "health/actuator", QosPreset::Status, Delivery::Latest));
  ASSERT_TRUE(states.open(*part, rt::topics::kActuatorState, Delivery::Queue, 256));
  ASSERT_TRUE(helps.open(*part, rt::topics::kHelp, Delivery::Queue, 16));
  ASSERT_TRUE(matched(frames));
  ASSERT_TRUE(matched(commands));
  ASSERT_TRUE(matched(percepts));
  ASSERT_TRUE(matched(merges));
  (void)health_of(h_actuator, 1);
  // The planner's commands reach the actuator before anything bad is sent.
  std::uint64_t before = 0;
  for (int i = 0; i < 100 && before == 0; ++i) {
    states.wait(50'000'000);
    while (m::ActuatorState* s = states.front()) {
      if (s->command_seq() > 5000) before = s->command_seq();
      states.pop();
    }
  }
  ASSERT_GT(before, 5000u) << "no command from the planner reached the actuator";

  // A frame whose byte count does not match its size.
  m::Frame f;
  f.seq(1);
  f.width(100);
  f.height(100);
  f.encoding(m::RGB8);
  f.data().assign(10, 0);
  frames.write(f);
  // A command with an unknown action, and one whose seq goes backwards.
  // Seqs are per writer (one writer's numbers never lock out another's), so
  // this writer first sends a newer one, then an older one.
  m::ActionCommand c;
  c.decision_seq(5000);
  c.action(static_cast<m::Action>(42));
  commands.write(c);
  c.decision_seq(before + 1000);
  c.action(m::ACTION_STOP);
  commands.write(c);
  c.decision_seq(before - 1);
  c.action(m::ACTION_FORWARD);
  commands.write(c);
  // A percept and a merge naming nodes that cannot exist.
  m::Percept p;
  p.node(99999);
  percepts.write(p);
  m::NodeMerge mg;
  mg.kept(3);
  mg.removed(3);
  merges.write(mg);

  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  const auto hc = health_of(h_clustering);
  const auto hp = health_of(h_planner);
  const auto ha = health_of(h_actuator);
  EXPECT_GE(hc.rejected(), 1u) << "clustering did not count the bad frame";
  EXPECT_GE(hp.rejected(), 2u) << "planner did not count the bad percept and merge";
  EXPECT_GE(ha.rejected(), 2u) << "actuator did not count the unknown action and the stale seq";

  // And everything goes on: cycles grow, the planner's commands are applied.
  const auto cycles = ha.cycles();
  while (states.front()) states.pop();
  std::uint64_t first = 0, last = 0;
  for (int i = 0; i < 40 && (first == 0 || last <= first); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    while (m::ActuatorState* s = states.front()) {
      if (!s->watchdog_stop()) {
        if (!first) first = s->command_seq();
        last = s->command_seq();
      }
      states.pop();
    }
  }
  EXPECT_GT(first, before);
  EXPECT_GT(last, first) << "the actuator stopped applying the planner's commands";
  EXPECT_GT(health_of(h_actuator, cycles + 10).cycles(), cycles);
  EXPECT_GT(health_of(h_planner, hp.cycles() + 5).cycles(), hp.cycles());
  EXPECT_GT(health_of(h_clustering, hc.cycles() + 5).cycles(), hc.cycles());

  // No camera runs here: the planner's percepts never come, so it stops the
  // robot and says perception is lost (planner.perception_timeout_s, 2 s).
  bool lost = false;
  for (int i = 0; i < 80 && !lost; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    while (m::HelpRequest* h = helps.front()) {
      lost = lost || h->reason() == m::HELP_PERCEPTION_LOST;
      helps.pop();
    }
  }
  EXPECT_TRUE(lost) << "no perception-lost help request from the planner";

  for (pid_t k : kids) kill(k, SIGTERM);
  for (pid_t k : kids) {
    int st = 0;
    waitpid(k, &st, 0);
    EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << "a component did not stop cleanly";
  }
}
