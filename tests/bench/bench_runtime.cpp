// Runtime benchmarks: DDS ping-pong raw and through the runtime, the
// periodic loop's wake-up latency, and the SPSC queue.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <thread>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "bench_common.hpp"
#include "engram/runtime/dds.hpp"
#include "engram/runtime/dds_env.hpp"
#include "engram/runtime/periodic_loop.hpp"
#include "engram/runtime/spsc_queue.hpp"
#include "engram/version.hpp"

namespace engram::bench {
namespace {

namespace dds = eprosima::fastdds::dds;
using msg::Frame;

std::string profile_file() { return rt::dds_env_or_exit("engram-bench").profile_file; }

// ---- raw Fast DDS: plain DataWriter/DataReader with the command preset's QoS ----
class RawEnd : public dds::DataReaderListener {
 public:
  RawEnd(int domain, const char* in, const char* out, bool echo) : echo_(echo) {
    auto* f = dds::DomainParticipantFactory::get_instance();
    f->load_XML_profiles_file(profile_file());
    dds::DomainParticipantQos pq;
    f->get_participant_qos_from_profile("engram_local", pq);
    part_ = f->create_participant(static_cast<dds::DomainId_t>(domain), pq);
    dds::TypeSupport ts(new msg::FramePubSubType());
    ts.register_type(part_);
    auto* tin = part_->create_topic(in, ts.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    auto* tout = part_->create_topic(out, ts.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    auto* pub = part_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    auto* sub = part_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    writer_ = pub->create_datawriter(tout, rt::writer_qos(rt::QosPreset::Commands));
    reader_ = sub->create_datareader(tin, rt::reader_qos(rt::QosPreset::Commands), this);
  }
  ~RawEnd() override {
    reader_->set_listener(nullptr);
    part_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(part_);
  }
  void on_data_available(dds::DataReader* r) override {
    dds::SampleInfo info;
    while (r->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (echo_) writer_->write(&sample_);
      else {
        last_stamp_.store(sample_.stamp_ns());
        wake_.post();
      }
    }
  }
  bool matched() {
    dds::PublicationMatchedStatus a;
    dds::SubscriptionMatchedStatus b;
    writer_->get_publication_matched_status(a);
    reader_->get_subscription_matched_status(b);
    return a.current_count > 0 && b.current_count > 0;
  }
  dds::DataWriter* writer_ = nullptr;
  dds::DataReader* reader_ = nullptr;
  rt::Wakeup wake_;
  std::atomic<std::int64_t> last_stamp_{0};

 private:
  dds::DomainParticipant* part_ = nullptr;
  Frame sample_;
  bool echo_;
};

// ---- through the runtime: Writer/Reader and the queue they feed ----
struct HopEnd {
  rt::Participant part;
  rt::Writer<Frame> writer;
  rt::Reader<Frame> reader;
  bool open(int domain, const char* in, const char* out, std::size_t bytes, const std::string& secure_dir) {
    auto p = rt::Participant::create(profile_file(), "engram_local", "bench", domain, rt::SecurityConfig{secure_dir, "bench"});
    if (!p) {
      fmt::print(stderr, "{}\n", p.error().message);
      return false;
    }
    part = std::move(p).value();
    return writer.open(part, out, rt::QosPreset::Commands).ok() &&
           reader.open(part, in, rt::QosPreset::Commands, rt::Delivery::Queue, 8, {},
                       [bytes](Frame& f) { f.data().reserve(bytes); })
               .ok();
  }
  bool matched() { return writer.matched() > 0 && reader.matched() > 0; }
};

volatile sig_atomic_t g_quit = 0;
extern "C" void on_quit(int) { g_quit = 1; }

int pong(const std::string& mode, int domain, const std::string& secure_dir) {
  signal(SIGTERM, on_quit);
  if (mode == "dds-raw") {
    RawEnd end(domain, "bench/ping", "bench/pong", true);
    while (!g_quit) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return 0;
  }
  HopEnd end;
  if (!end.open(domain, "bench/ping", "bench/pong", 921600, secure_dir)) return 1;
  while (!g_quit) {
    if (!end.reader.wait(50'000'000)) continue;
    while (Frame* f = end.reader.front()) {
      end.writer.write(*f);
      end.reader.pop();
    }
  }
  return 0;
}

}  // namespace

int bench_dds(const std::string& mode, const Args& a, const char* self) {
  const int domain = static_cast<int>(a.num("domain", 30 + getpid() % 50));
  apply_fifo(a);
  const std::string secure = a.str("secure", "");
  if (!secure.empty() && mode != "dds-hop") {
    fmt::print(stderr, "engram-bench: --secure DIR is for dds-hop\n");
    return 2;
  }
  if (a.str("role", "ping") == "pong") return pong(mode, domain, secure);

  const auto bytes = static_cast<std::size_t>(a.num("bytes", 64));
  const long long count = a.num("count", 10000);
  if (bytes < 1 || bytes > msg::MAX_FRAME_BYTES || count < 1) {
    fmt::print(stderr, "engram-bench: --bytes must be in [1, {}] and --count >= 1\n", msg::MAX_FRAME_BYTES);
    return 2;
  }
  const pid_t child = fork();
  if (child == 0) {
    const std::string d = std::to_string(domain), f = std::to_string(a.num("fifo", 0));
    if (secure.empty())
      execl(self, self, mode.c_str(), "--role", "pong", "--domain", d.c_str(), "--fifo", f.c_str(), static_cast<char*>(nullptr));
    else
      execl(self, self, mode.c_str(), "--role", "pong", "--domain", d.c_str(), "--fifo", f.c_str(), "--secure", secure.c_str(),
            static_cast<char*>(nullptr));
    _exit(127);
  }
  Frame ping;
  ping.data().assign(bytes, 0xAB);
  std::vector<double> one_way_us;
  one_way_us.reserve(static_cast<std::size_t>(count));
  const long long warmup = std::min<long long>(100, count);
  int rc = 0;
  {
    std::unique_ptr<RawEnd> raw;
    std::unique_ptr<HopEnd> hop;
    if (mode == "dds-raw") raw = std::make_unique<RawEnd>(domain, "bench/pong", "bench/ping", false);
    else {
      hop = std::make_unique<HopEnd>();
      if (!hop->open(domain, "bench/pong", "bench/ping", bytes, secure)) rc = 1;
    }
    auto matched = [&] { return raw ? raw->matched() : hop->matched(); };
    for (int i = 0; rc == 0 && i < 1000 && !matched(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (rc == 0 && !matched()) {
      fmt::print(stderr, "engram-bench: the pong process did not match within 10 s\n");
      rc = 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    long long lost = 0;
    for (long long i = 0; rc == 0 && i < count + warmup; ++i) {
      const std::int64_t t0 = rt::monotonic_ns();
      ping.seq(static_cast<std::uint64_t>(i));
      ping.stamp_ns(t0);
      bool got = false;
      if (raw) {
        raw->writer_->write(&ping);
        while (!got && raw->wake_.wait_for(1'000'000'000)) got = raw->last_stamp_.load() == t0;
      } else {
        hop->writer.write(ping);
        while (!got && hop->reader.wait(1'000'000'000)) {
          while (Frame* f = hop->reader.front()) {
            got = got || f->stamp_ns() == t0;
            hop->reader.pop();
          }
        }
      }
      const std::int64_t t1 = rt::monotonic_ns();
      if (!got) {
        ++lost;
        continue;
      }
      if (i >= warmup) one_way_us.push_back(static_cast<double>(t1 - t0) / 2e3);
      if (i % 1000 == 0) fmt::print(stderr, "\r{} {}/{}", mode, i, count + warmup);
    }
    fmt::print(stderr, "\n");
    if (lost) fmt::print(stderr, "engram-bench: {} round trips timed out\n", lost);
  }
  kill(child, SIGTERM);
  waitpid(child, nullptr, 0);
  if (rc) return rc;
  const Summary s = summarize(one_way_us);
  Json()
      .str("bench", mode)
      .integer("bytes", static_cast<long long>(bytes))
      .str("security", secure.empty() ? "off" : "on")
      .integer("count", static_cast<long long>(one_way_us.size()))
      .num("p50_us", s.p50)
      .num("p99_us", s.p99)
      .num("p999_us", s.p999)
      .num("max_us", s.max)
      .num("mean_us", s.mean)
      .integer("fifo", a.num("fifo", 0))
      .print();
  return 0;
}

int bench_loop(const Args& a) {
  apply_fifo(a);
  rt::LoopConfig cfg;
  cfg.period_ns = a.num("period-us", 1000) * 1000;
  const double seconds = a.real("seconds", 10);
  cfg.max_cycles = static_cast<std::uint64_t>(seconds * 1e9 / static_cast<double>(cfg.period_ns));
  if (cfg.period_ns < 10'000 || cfg.max_cycles < 1) {
    fmt::print(stderr, "engram-bench: --period-us must be >= 10 and --seconds long enough for one cycle\n");
    return 2;
  }
  rt::PeriodicLoop loop(cfg);
  fmt::print(stderr, "loop: {} cycles of {} us\n", cfg.max_cycles, cfg.period_ns / 1000);
  loop.run([](const rt::CycleInfo&) { return rt::CycleResult::Continue; });
  const auto w = loop.stats().wake_latency.percentiles();
  Json()
      .str("bench", "loop")
      .integer("period_us", cfg.period_ns / 1000)
      .integer("cycles", static_cast<long long>(loop.stats().cycles.load()))
      .num("wake_p50_us", w.p50_us)
      .num("wake_p99_us", w.p99_us)
      .num("wake_p999_us", w.p999_us)
      .num("wake_max_us", w.max_us)
      .integer("deadline_misses", static_cast<long long>(loop.stats().deadline_misses.load()))
      .integer("fifo", a.num("fifo", 0))
      .print();
  return 0;
}

int bench_spsc(const Args& a) {
  apply_fifo(a);
  const auto n = static_cast<std::uint64_t>(a.num("count", 20'000'000));
  rt::SpscQueue<std::uint64_t> q(4096);
  std::uint64_t sum = 0;
  const std::int64_t t0 = rt::monotonic_ns();
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < n; ++i)
      while (!q.try_push(i)) {
      }
  });
  for (std::uint64_t got = 0; got < n;) {
    if (auto* v = q.front()) {
      sum += *v;
      q.pop();
      ++got;
    }
  }
  producer.join();
  const double secs = static_cast<double>(rt::monotonic_ns() - t0) / 1e9;
  if (sum != n * (n - 1) / 2) {
    fmt::print(stderr, "engram-bench: spsc sum mismatch\n");
    return 1;
  }
  // Round trip: one value there and back through two queues.
  rt::SpscQueue<std::uint64_t> there(64), back(64);
  const std::uint64_t rounds = std::max<std::uint64_t>(1, n / 20);
  std::thread echo([&] {
    for (std::uint64_t i = 0; i < rounds; ++i) {
      std::uint64_t* v;
      while (!(v = there.front())) {
      }
      const std::uint64_t x = *v;
      there.pop();
      while (!back.try_push(x)) {
      }
    }
  });
  const std::int64_t r0 = rt::monotonic_ns();
  for (std::uint64_t i = 0; i < rounds; ++i) {
    while (!there.try_push(i)) {
    }
    while (!back.front()) {
    }
    back.pop();
  }
  const double rt_ns = static_cast<double>(rt::monotonic_ns() - r0) / static_cast<double>(rounds);
  echo.join();
  Json()
      .str("bench", "spsc")
      .integer("count", static_cast<long long>(n))
      .num("ops_per_s", static_cast<double>(n) / secs)
      .num("round_trip_ns", rt_ns)
      .integer("fifo", a.num("fifo", 0))
      .print();
  return 0;
}

}  // namespace engram::bench
