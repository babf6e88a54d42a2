// Every topic type round-trips between two participants through the
// runtime's Writer/Reader, and a Reader into a full queue counts drops.
#include "engram/runtime/dds.hpp"
#include "engram/runtime/dds_env.hpp"
#include "engram/runtime/robots.hpp"
#include "engram/runtime/file_transfer.hpp"
#include "engram/runtime/link_health.hpp"
#include "engram/runtime/topics.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <vector>
#include <thread>

#include "engram/version.hpp"
#include "../support/raw_type.hpp"

using namespace engram;
using namespace engram::rt;
namespace m = engram::msg;

namespace {
std::string profile() { return std::string(kSourceDir) + "/config/dds/local.xml"; }
// Its tests run one at a time (ONE_AT_A_TIME in tests/CMakeLists.txt); the
// domain still differs per process, away from a second build run at once.
int domain() { return 40 + static_cast<int>(getpid() % 100); }

Participant make(const char* name) {
  auto p = Participant::create(profile(), "engram_local", name, domain());
  EXPECT_TRUE(p) << p.error().message;
  return std::move(p).value();
}

template <typename T>
bool wait_matched(Writer<T>& w, Reader<T>& r) {
  for (int i = 0; i < 500; ++i) {
    if (w.matched() > 0 && r.matched() > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

template <typename T>
void round_trip(const T& sample, QosPreset preset, Delivery delivery) {
  Participant a = make("a");
  Participant b = make("b");
  Writer<T> w;
  Reader<T> r;
  const std::string topic = "test/roundtrip";
  ASSERT_TRUE(w.open(a, topic, preset));
  ASSERT_TRUE(r.open(b, topic, preset, delivery, 4));
  ASSERT_TRUE(wait_matched(w, r));
  bool got = false;
  for (int attempt = 0; attempt < 50 && !got; ++attempt) {
    ASSERT_TRUE(w.write(sample));
    if (!r.wait(200'000'000)) continue;
    if (delivery == Delivery::Latest) {
      ASSERT_EQ(r.read_latest(), ReadStatus::NewData);
      EXPECT_TRUE(r.latest() == sample);
    } else {
      ASSERT_NE(r.front(), nullptr);
      EXPECT_TRUE(*r.front() == sample);
      r.pop();
    }
    got = true;
  }
  EXPECT_TRUE(got);
}

m::SimPose pose() {
  m::SimPose p;
  p.x(3);
  p.y(-4);
  p.heading(5);
  p.stamp_ns(123456789);
  p.command_seq(77);
  return p;
}
}  // namespace

TEST(DdsRoundTrip, Frame921600Bytes) {
  m::Frame f;
  f.seq(42);
  f.stamp_ns(1'700'000'000'000'000'000);
  f.width(640);
  f.height(480);
  f.encoding(m::RGB8);
  f.data().resize(640 * 480 * 3);
  for (std::size_t i = 0; i < f.data().size(); ++i) f.data()[i] = static_cast<std::uint8_t>(i * 7);
  f.has_pose(true);
  f.pose(pose());
  round_trip(f, QosPreset::Frames, Delivery::Latest);
}

TEST(DdsRoundTrip, SimPose) { round_trip(pose(), QosPreset::Status, Delivery::Latest); }

TEST(DdsRoundTrip, Percept) {
  m::Percept p;
  p.frame_seq(9);
  p.frame_stamp_ns(99);
  p.node(12);
  p.distance(0.25f);
  p.node_count(64);
  p.memory_version(3);
  p.learned(true);
  p.has_pose(true);
  p.pose(pose());
  round_trip(p, QosPreset::Commands, Delivery::Queue);
}

TEST(DdsRoundTrip, GoalNode) {
  m::GoalNode g;
  g.goal_seq(5);
  g.valid(true);
  g.node(17);
  g.distance(1.5f);
  g.memory_version(8);
  round_trip(g, QosPreset::Latched, Delivery::Latest);
}

TEST(DdsRoundTrip, NodeMerge) {
  m::NodeMerge n;
  n.merge_seq(1);
  n.kept(2);
  n.removed(5);
  n.moved(9);
  n.memory_version(10);
  round_trip(n, QosPreset::Events, Delivery::Queue);
}

TEST(DdsRoundTrip, MemoryView) {
  m::MemoryView v;
  v.memory_version(4);
  v.node_count(3);
  v.thumb_width(16);
  v.thumb_height(12);
  v.counts({1, 2, 3});
  v.thumbs(std::vector<std::uint8_t>(3 * 16 * 12, 200));
  round_trip(v, QosPreset::Status, Delivery::Latest);
}

TEST(DdsRoundTrip, Goal) {
  m::Goal g;
  g.goal_seq(3);
  g.kind(m::GOAL_IMAGE);
  g.node(0);
  g.width(160);
  g.height(120);
  g.encoding(m::GRAY8);
  g.image(std::vector<std::uint8_t>(160 * 120, 17));
  round_trip(g, QosPreset::Latched, Delivery::Latest);
}

TEST(DdsRoundTrip, OverrideAndMode) {
  m::Override o;
  o.seq(11);
  o.action(m::ACTION_SPIN_LEFT);
  round_trip(o, QosPreset::Commands, Delivery::Queue);
  m::ModeRequest r;
  r.seq(2);
  r.mode(m::MODE_SEEK);
  r.learning(true);
  round_trip(r, QosPreset::Latched, Delivery::Latest);
}

TEST(DdsRoundTrip, ActionCommand) {
  m::ActionCommand c;
  c.decision_seq(100);
  c.action(m::ACTION_FORWARD);
  c.source(m::SOURCE_OPERATOR);
  c.frame_seq(99);
  c.frame_stamp_ns(5);
  c.decided_ns(6);
  c.plan_length(4);
  round_trip(c, QosPreset::Commands, Delivery::Queue);
}

TEST(DdsRoundTrip, HelpRequest) {
  m::HelpRequest h;
  h.help_seq(1);
  h.decision_seq(2);
  h.reason(m::HELP_OVER_ESTIMATE);
  h.current_node(3);
  h.goal_node(4);
  h.steps_taken(10);
  h.estimate(6);
  h.nodes({3, 4});
  round_trip(h, QosPreset::Events, Delivery::Queue);
}

TEST(DdsRoundTrip, PlanView) {
  m::PlanView p;
  p.decision_seq(1);
  p.current_node(2);
  p.goal_node(3);
  p.has_path(true);
  p.probability(0.5f);
  p.nodes({2, 7, 3});
  p.actions({m::ACTION_FORWARD, m::ACTION_SPIN_RIGHT});
  round_trip(p, QosPreset::Status, Delivery::Latest);
}

TEST(DdsRoundTrip, ActuatorState) {
  m::ActuatorState s;
  s.command_seq(5);
  s.action(m::ACTION_BACK);
  s.source(m::SOURCE_EXPLORE);
  s.done(true);
  s.done_stamp_ns(10);
  s.frame_seq(4);
  s.frame_stamp_ns(3);
  s.applied_ns(9);
  s.watchdog_stop(false);
  s.rejected(1);
  round_trip(s, QosPreset::Commands, Delivery::Latest);
}

TEST(DdsRoundTrip, Health) {
  m::Health h;
  h.name("planner");
  h.stamp_ns(1);
  h.state(2);
  h.period_us(100000);
  h.cycles(10);
  h.deadline_misses(1);
  h.exec_p50_us(1.5);
  h.exec_p99_us(2.5);
  h.exec_max_us(3.5);
  h.wake_p50_us(4.5);
  h.wake_p99_us(5.5);
  h.wake_p999_us(6.5);
  h.wake_max_us(7.5);
  h.queue_drops(2);
  h.rejected(3);
  h.learn_steps(4);
  h.status("ok");
  round_trip(h, QosPreset::Status, Delivery::Latest);
}

TEST(DdsReader, FullQueueCountsDropsInsteadOfBlocking) {
  Participant a = make("a");
  Participant b = make("b");
  Writer<m::Override> w;
  Reader<m::Override> r;
  ASSERT_TRUE(w.open(a, "test/full", QosPreset::Events));
  ASSERT_TRUE(r.open(b, "test/full", QosPreset::Events, Delivery::Queue, 4));
  ASSERT_TRUE(wait_matched(w, r));
  m::Override o;
  o.action(m::ACTION_FORWARD);
  for (std::uint64_t i = 1; i <= 20; ++i) {
    o.seq(i);
    ASSERT_TRUE(w.write(o));
  }
  for (int i = 0; i < 200 && r.received() < 20; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(r.received(), 20u);
  EXPECT_EQ(r.drops(), 16u);  // capacity 4, nobody popped
  for (std::uint64_t i = 1; i <= 4; ++i) {
    ASSERT_NE(r.front(), nullptr);
    EXPECT_EQ(r.front()->seq(), i);  // the first four were kept, in order
    r.pop();
  }
  EXPECT_EQ(r.front(), nullptr);
}

TEST(DdsReader, ValidatorRejectsImpossibleValues) {
  Participant a = make("a");
  Participant b = make("b");
  Writer<m::Override> w;
  Reader<m::Override> r;
  ASSERT_TRUE(w.open(a, "test/valid", QosPreset::Events));
  ASSERT_TRUE(r.open(b, "test/valid", QosPreset::Events, Delivery::Queue, 8,
                     [](const m::Override& s) { return static_cast<std::uint32_t>(s.action()) <= m::ACTION_BACK; }));
  ASSERT_TRUE(wait_matched(w, r));
  m::Override o;
  o.seq(1);
  o.action(static_cast<m::Action>(42));
  ASSERT_TRUE(w.write(o));
  o.seq(2);
  o.action(m::ACTION_SPIN_RIGHT);
  ASSERT_TRUE(w.write(o));
  for (int i = 0; i < 200 && r.received() < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(r.rejected(), 1u);
  ASSERT_NE(r.front(), nullptr);
  EXPECT_EQ(r.front()->seq(), 2u);
}

TEST(DdsWriter, PublishFromOutboxArrives) {
  Participant a = make("a");
  Participant b = make("b");
  Writer<m::ActionCommand> w;
  Reader<m::ActionCommand> r;
  ASSERT_TRUE(w.open(a, "test/outbox", QosPreset::Commands, 8));
  ASSERT_TRUE(r.open(b, "test/outbox", QosPreset::Commands, Delivery::Queue, 64));
  ASSERT_TRUE(wait_matched(w, r));
  m::ActionCommand c;
  for (std::uint64_t i = 1; i <= 5; ++i) {
    c.decision_seq(i);
    EXPECT_TRUE(w.publish(c));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  for (int i = 0; i < 200 && r.received() < 5; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::uint64_t expect = 1;
  while (auto* s = r.front()) {
    EXPECT_EQ(s->decision_seq(), expect++);
    r.pop();
  }
  EXPECT_EQ(expect, 6u);
}

// Fast DDS 2.9 delivers bounded types (all of engram's) between processes
// of one host by data sharing unless told not to. With it, the clustering
// could stop receiving camera/frame for good while readers came and went
// (tests/bench/reader_churn.sh). Within one process Fast DDS uses neither,
// so that the pipeline leaves no data-sharing segment is checked across
// processes, in tests/record/test_record.sh.
TEST(DdsQos, DataSharingIsOffInEveryPreset) {
  for (QosPreset q : {QosPreset::Frames, QosPreset::Commands, QosPreset::Events, QosPreset::Latched, QosPreset::Status,
                      QosPreset::Operator}) {
    EXPECT_EQ(writer_qos(q).data_sharing().kind(), eprosima::fastdds::dds::OFF) << static_cast<int>(q);
    EXPECT_EQ(reader_qos(q).data_sharing().kind(), eprosima::fastdds::dds::OFF) << static_cast<int>(q);
  }
}

TEST(DdsParticipant, BadProfileFileAndNameAreClearErrors) {
  auto p = Participant::create("/nonexistent.xml", "engram_local", "x");
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("/nonexistent.xml"), std::string::npos);
  auto q = Participant::create(profile(), "no_such_profile", "x");
  ASSERT_FALSE(q);
  EXPECT_NE(q.error().message.find("no_such_profile"), std::string::npos);
  setenv("ENGRAM_DDS_LOG", "verbose", 1);
  auto l = Participant::create(profile(), "engram_local", "x", domain());
  unsetenv("ENGRAM_DDS_LOG");
  ASSERT_FALSE(l);
  EXPECT_NE(l.error().message.find("ENGRAM_DDS_LOG is 'verbose'"), std::string::npos) << l.error().message;
}

using RawModeType = engram::test::RawType<m::ModeRequestPubSubType>;

// Found by tests/fuzz/fuzz_samples: a payload whose encapsulation header is
// not CDR made the generated type support throw inside take_next_sample, on
// the listener thread, ending the process. Now the sample is dropped and the
// reader goes on to the next good one.
TEST(DdsReader, ASampleOfDamagedBytesIsDroppedAndTheReaderGoesOn) {
  Participant a = make("a");
  Participant hostile = make("hostile");
  Participant b = make("b");
  const std::string topic = "test/hostile";
  Writer<m::ModeRequest> good;
  Reader<m::ModeRequest> r;
  ASSERT_TRUE(good.open(a, topic, QosPreset::Events));
  ASSERT_TRUE(r.open(b, topic, QosPreset::Events, Delivery::Queue, 8));

  namespace fdds = eprosima::fastdds::dds;
  auto* raw_type = new RawModeType();
  fdds::TypeSupport ts(raw_type);
  ASSERT_EQ(ts.register_type(hostile.raw()), ReturnCode_t::RETCODE_OK);
  fdds::Topic* t = hostile.raw()->create_topic(topic, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  ASSERT_NE(t, nullptr);
  fdds::Publisher* pub = hostile.raw()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  ASSERT_NE(pub, nullptr);
  fdds::DataWriter* bad = pub->create_datawriter(t, good.raw()->get_qos());
  ASSERT_NE(bad, nullptr);
  for (int i = 0; i < 500 && (r.matched() < 2 || good.matched() < 1); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(r.matched(), 2);

  m::ModeRequest dummy;
  raw_type->bytes = {0x07, 0x01, 0x00, 0x00, 1, 2, 3, 4, 5, 6, 7, 8};  // encapsulation byte 0 must be 0
  ASSERT_TRUE(bad->write(&dummy));
  raw_type->bytes = {0x00, 0x01, 0x00, 0x00, 1, 2};  // CDR, but ends inside the first field
  ASSERT_TRUE(bad->write(&dummy));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  m::ModeRequest ok;
  ok.seq(77);
  ok.mode(m::MODE_SEEK);
  ASSERT_TRUE(good.write(ok));
  const m::ModeRequest* got = nullptr;
  for (int i = 0; i < 300 && !(got = r.front()); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_NE(got, nullptr);
  EXPECT_EQ(got->seq(), 77u);
  EXPECT_EQ(got->mode(), m::MODE_SEEK);
  pub->delete_datawriter(bad);
  hostile.raw()->delete_publisher(pub);
  hostile.raw()->delete_topic(t);
}

// Robots: a robot's participants are named ROBOT/PROGRAM and its entities are
// in the partition ROBOT. Another robot's reader never matches; the
// directory sees the robot and its program, and choose_robot takes the one
// robot there, refuses one that is absent and a bad name.
TEST(DdsRobots, APartitionPerRobotAndADirectoryThatFindsThem) {
  EXPECT_EQ(robot_name_problem("robot_1"), "");
  EXPECT_NE(robot_name_problem("1robot").find("start with a letter"), std::string::npos);
  EXPECT_NE(robot_name_problem("a-b").find("not '-'"), std::string::npos);
  EXPECT_NE(robot_name_problem(""), "");
  EXPECT_EQ(robot_name_problem(host_robot_name()), "");

  RobotDirectory dir;
  auto tool = Participant::create(profile(), "engram_local", "tool", domain(), {}, {}, &dir);
  ASSERT_TRUE(tool) << tool.error().message;
  auto a = Participant::create(profile(), "engram_local", robot_participant_name("alpha", "engram-camera"), domain(), {}, "alpha");
  auto a2 = Participant::create(profile(), "engram_local", "reader-alpha", domain(), {}, "alpha");
  auto b = Participant::create(profile(), "engram_local", "reader-beta", domain(), {}, "beta");
  ASSERT_TRUE(a && a2 && b);
  Writer<m::SimPose> w;
  Reader<m::SimPose> same, other;
  ASSERT_TRUE(w.open(*a, "robots/pose", QosPreset::Status));
  ASSERT_TRUE(same.open(*a2, "robots/pose", QosPreset::Status, Delivery::Latest));
  ASSERT_TRUE(other.open(*b, "robots/pose", QosPreset::Status, Delivery::Latest));
  ASSERT_TRUE(wait_matched(w, same));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(other.matched(), 0) << "a reader of robot beta matched robot alpha's writer";
  EXPECT_EQ(w.matched(), 1);

  const auto seen = dir.wait("alpha", 5'000'000'000);
  ASSERT_EQ(seen.size(), 1u) << describe_robots(seen);  // the readers are not named as robots' components
  EXPECT_EQ(seen[0].name, "alpha");
  EXPECT_EQ(seen[0].programs, std::set<std::string>{"engram-camera"});
  auto one = choose_robot(dir, "", true, 2'000'000'000, domain());
  ASSERT_TRUE(one) << one.error().message;
  EXPECT_EQ(one->name, "alpha");
  auto absent = choose_robot(dir, "gamma", true, 300'000'000, domain());
  ASSERT_FALSE(absent);
  EXPECT_EQ(absent.error().code, 2);
  EXPECT_NE(absent.error().message.find("no robot 'gamma'"), std::string::npos) << absent.error().message;
  EXPECT_NE(absent.error().message.find("alpha (engram-camera)"), std::string::npos) << absent.error().message;
  EXPECT_FALSE(choose_robot(dir, "9", false, 0, domain()));
  // Moved to beta, a participant's new reader matches beta only.
  auto c = Participant::create(profile(), "engram_local", "mover", domain());
  ASSERT_TRUE(c);
  ASSERT_TRUE(c->set_robot("beta"));
  EXPECT_EQ(c->robot(), "beta");
  tool->raw()->set_listener(nullptr);
}

// A file between robots through the console: fetched whole from one robot's
// server; pushed to another's receiver, where a flipped byte is refused with
// the file there untouched, a push stopped halfway resumes (also after the
// receiver restarts), and the whole file becomes FILE.incoming, then FILE
// at the next start with the one it replaced kept.
TEST(DdsFileTransfer, FetchPushRefuseAFlippedByteResumeAndAdopt) {
  const std::string dir = ::testing::TempDir() + "/engram-transfer-" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::vector<std::uint8_t> bytes(200'000);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>((i * 2654435761u) >> 13);
  auto write = [](const std::string& path, const std::vector<std::uint8_t>& b) {
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  };
  auto read = [](const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  };
  write(dir + "/a.mem", bytes);
  const std::vector<std::uint8_t> old{'o', 'l', 'd'};
  write(dir + "/b.mem", old);

  auto robot_a = Participant::create(profile(), "engram_local", "alpha/engram-clustering", domain(), {}, "alpha");
  auto robot_b = Participant::create(profile(), "engram_local", "beta/engram-clustering", domain(), {}, "beta");
  auto console_a = Participant::create(profile(), "engram_local", "console-a", domain(), {}, "alpha");
  auto console_b = Participant::create(profile(), "engram_local", "console-b", domain(), {}, "beta");
  ASSERT_TRUE(robot_a && robot_b && console_a && console_b);
  FileServer server;
  ASSERT_TRUE(server.start(*robot_a, topics::kMemoryFile, "memory", dir + "/a.mem"));
  std::atomic<int> done{0};
  auto receiver = std::make_unique<FileReceiver>();
  ASSERT_TRUE(receiver->start(*robot_b, topics::kMemoryFileStatus, "memory", dir + "/b.mem", [&] { ++done; }));

  auto got = fetch_file(*console_a, topics::kMemoryFile, "memory", 10);
  ASSERT_TRUE(got) << got.error().message;
  EXPECT_EQ(got->data, bytes);
  EXPECT_EQ(got->sha256, sha256_of(bytes.data(), bytes.size()));
  auto none = fetch_file(*console_a, topics::kMemoryFile, "chain", 1);  // nobody serves that kind
  EXPECT_FALSE(none);

  PushOptions flip;
  flip.flip_byte = 150'000;
  auto refused = push_file(*console_b, topics::kMemoryFileStatus, "memory", *got, flip);
  ASSERT_TRUE(refused) << refused.error().message;
  EXPECT_EQ(refused->state(), msg::FILE_REFUSED);
  EXPECT_NE(refused->reason().to_string().find("refused"), std::string::npos) << refused->reason().to_string();
  EXPECT_EQ(read(dir + "/b.mem"), old) << "a refused file must leave the one there untouched";
  EXPECT_FALSE(std::filesystem::exists(dir + "/b.mem.incoming"));
  EXPECT_EQ(done.load(), 0);

  PushOptions two;
  two.max_chunks = 2;
  auto stopped = push_file(*console_b, topics::kMemoryFileStatus, "memory", *got, two);
  ASSERT_FALSE(stopped);
  EXPECT_NE(stopped.error().message.find("stopped after 2 chunks"), std::string::npos) << stopped.error().message;
  EXPECT_EQ(std::filesystem::file_size(dir + "/b.mem.part"), 2 * msg::MAX_CHUNK_BYTES);

  // The receiving component restarts; the push goes on from what it has.
  receiver.reset();
  receiver = std::make_unique<FileReceiver>();
  ASSERT_TRUE(receiver->start(*robot_b, topics::kMemoryFileStatus, "memory", dir + "/b.mem", [&] { ++done; }));
  std::vector<std::string> said;
  PushOptions rest;
  rest.say = [&](const std::string& m) { said.push_back(m); };
  auto saved = push_file(*console_b, topics::kMemoryFileStatus, "memory", *got, rest);
  ASSERT_TRUE(saved) << saved.error().message;
  EXPECT_EQ(saved->state(), msg::FILE_SAVED) << saved->reason().to_string();
  ASSERT_FALSE(said.empty());
  EXPECT_NE(said[0].find("has 131072 of 200000 bytes"), std::string::npos) << said[0];
  EXPECT_EQ(done.load(), 1);
  EXPECT_EQ(read(dir + "/b.mem"), old) << "used only at the next start";
  EXPECT_EQ(read(dir + "/b.mem.incoming"), bytes);

  auto adopted = adopt_incoming(dir + "/b.mem");
  ASSERT_TRUE(adopted) << adopted.error().message;
  EXPECT_TRUE(*adopted);
  EXPECT_EQ(read(dir + "/b.mem"), bytes);
  EXPECT_EQ(read(dir + "/b.mem.previous"), old);
  EXPECT_FALSE(*adopt_incoming(dir + "/b.mem"));  // nothing more to adopt
  // A damaged record of a transfer begun is not an error: it starts over.
  receiver.reset();
  std::ofstream(dir + "/b.mem.part.sha256") << std::string(64, 'z') << " 12\n";
  receiver = std::make_unique<FileReceiver>();
  EXPECT_TRUE(receiver->start(*robot_b, topics::kMemoryFileStatus, "memory", dir + "/b.mem", {}));
  receiver.reset();
  server.stop();
  std::filesystem::remove_all(dir);
}

// ---- Links that heal themselves (engram/runtime/link_health.hpp) ----
namespace {
// A writer component `writer` (its health/NAME saying what it wrote) and a
// reader component `reader` whose healer watches topic t; ENGRAM_FAULT_SILENT
// makes the reader's first opens hear nothing, as Fast DDS's silent links.
template <class T>
struct HealRig {
  Participant wp, rp;
  Writer<T> w;
  Writer<m::Health> health;
  Reader<T> r;
  LinkHealer healer;
  HealRig(const Topic<T>& t, const char* writer, const char* reader, const char* fault, bool escalate = true) {
    if (fault) setenv("ENGRAM_FAULT_SILENT", fault, 1);
    wp = make(writer);
    rp = make(reader);
    EXPECT_TRUE(w.open(wp, t));
    EXPECT_TRUE(health.open(wp, std::string("health/") + writer, QosPreset::Status));
    EXPECT_TRUE(r.open(rp, t, Delivery::Queue, 64));
    healer.open(rp, reader, LinkHealer::Options{true, 0.5, 3, escalate}, "test");
    EXPECT_TRUE(wait_matched(w, r));
  }
  ~HealRig() {
    healer.close();
    unsetenv("ENGRAM_FAULT_SILENT");
  }
  // Writes a sample every 20 ms (when `write`), health and a check every
  // 100 ms, for up to `seconds` or until done() says so.
  LinkHealer::Outcome run(double seconds, bool write, std::string& why, const std::function<bool()>& done) {
    m::Health h;
    h.name("writer");
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    for (int i = 0; std::chrono::steady_clock::now() < end; ++i) {
      if (write) w.write(T{});
      while (r.front()) r.pop();
      if (i % 5 == 0) {
        fill_published(wp, h);
        health.write(h);
        if (healer.check(monotonic_ns(), why) == LinkHealer::Outcome::Restart) return LinkHealer::Outcome::Restart;
        if (done && done()) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return LinkHealer::Outcome::Fine;
  }
};
}  // namespace

TEST(DdsLinkHealing, HealthSaysWhatEachWriterWrote) {
  Participant p = make("writer");
  Writer<m::ActionCommand> w;
  ASSERT_TRUE(w.open(p, topics::kCommand));
  for (int i = 0; i < 3; ++i) w.write(m::ActionCommand{});
  m::Health h;
  fill_published(p, h);
  ASSERT_EQ(h.published().size(), 1u);
  EXPECT_EQ(h.published()[0].topic().to_string(), "planner/command");
  EXPECT_EQ(h.published()[0].count(), 3u);
  w.close();
  fill_published(p, h);
  EXPECT_TRUE(h.published().empty()) << "a closed writer is no longer listed";
}

TEST(DdsLinkHealing, ASilentReaderIsRecreatedAndHearsAgain) {
  HealRig<m::ActionCommand> rig(topics::kCommand, "planner", "actuator", "planner/command:1");
  std::string why;
  rig.run(0.3, true, why, {});  // shorter than link.heal_after_s
  EXPECT_EQ(rig.r.received(), 0u) << "the fault injection did not silence the link";
  EXPECT_EQ(rig.healer.heals(), 0u);
  const auto out = rig.run(10.0, true, why, [&] { return rig.r.received() > 0; });
  EXPECT_EQ(out, LinkHealer::Outcome::Fine) << why;
  EXPECT_EQ(rig.healer.heals(), 1u);
  EXPECT_EQ(rig.r.reopened(), 1u);
  EXPECT_GT(rig.r.received(), 0u) << "the recreated reader heard nothing";
}

TEST(DdsLinkHealing, ALinkSilentAfterItsReaderWasRecreatedAsksForANewParticipant) {
  HealRig<m::Percept> rig(topics::kPercept, "clustering", "planner", "memory/percept:2");
  std::string why;
  const auto out = rig.run(15.0, true, why, {});
  ASSERT_EQ(out, LinkHealer::Outcome::Restart);
  EXPECT_EQ(rig.healer.heals(), 1u);
  EXPECT_NE(why.find("memory/percept stayed silent after its reader was recreated"), std::string::npos) << why;
  EXPECT_EQ(rig.r.received(), 0u);
}

TEST(DdsLinkHealing, AWriterThatWritesNothingIsNotASilentLink) {
  HealRig<m::ActionCommand> rig(topics::kCommand, "planner", "actuator", nullptr);
  std::string why;
  EXPECT_EQ(rig.run(2.0, false, why, {}), LinkHealer::Outcome::Fine) << why;  // an idle planner commands nothing
  EXPECT_EQ(rig.healer.heals(), 0u);
  EXPECT_EQ(rig.run(2.0, true, why, {}), LinkHealer::Outcome::Fine) << why;  // a link that hears
  EXPECT_EQ(rig.healer.heals(), 0u);
  EXPECT_GT(rig.r.received(), 0u);
}

TEST(DdsLinkHealing, AToolRecreatesTheReaderAgainInsteadOfExiting) {
  HealRig<m::HelpRequest> rig(topics::kHelp, "planner", "demo_operator", "planner/help:2", /*escalate=*/false);
  std::string why;
  const auto out = rig.run(15.0, true, why, [&] { return rig.r.received() > 0; });
  EXPECT_EQ(out, LinkHealer::Outcome::Fine) << why;
  EXPECT_EQ(rig.healer.heals(), 2u) << "silent after the first recreation, heard after the second";
  EXPECT_GT(rig.r.received(), 0u);
}
