#pragma once
// The DDS layer: a participant from a named XML profile, and typed
// Writer<T> / Reader<T> that hand samples to and from the periodic loop
// without locks.
//
// Reader<T>: the Fast DDS listener thread takes each sample into a
// preallocated slot of a SlotQueue (every sample, in order) or of a Mailbox
// (latest value only). A full queue drops the sample and counts it; the
// listener never blocks. A validator may reject impossible values (counted).
//
// Writer<T>: write() is the plain blocking DDS write (not real-time safe).
// publish() is real-time safe: it copies the sample into a preallocated
// outbox slot and wakes a sender thread that does the DDS write.
//
// Entities hold a shared handle to their participant; the participant and
// everything in it are deleted when the last handle goes, which must happen
// before main() returns (never in static destructors).
#include <semaphore.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <ctime>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "engram/runtime/clock.hpp"
#include "engram/runtime/mailbox.hpp"
#include "engram/runtime/msgs.hpp"
#include "engram/runtime/periodic_loop.hpp"
#include "engram/runtime/result.hpp"
#include "engram/runtime/security.hpp"
#include "engram/runtime/wakeup.hpp"
#include "engram/runtime/slot_queue.hpp"

namespace engram::rt {

namespace dds = eprosima::fastdds::dds;

/// QoS presets for the kinds of topic.
/// How many samples a Journal topic keeps for late joiners.
inline constexpr int kJournalDepth = 4096;

enum class QosPreset : std::uint8_t {
  Frames,    // best effort, keep last 1: a late frame is worth nothing
  Commands,  // reliable, keep last 8, volatile
  Events,    // reliable, keep last 256: merges and help requests, none lost
  Latched,   // reliable, transient local, keep last 1: goals, mode; late joiners get the last
  Status,    // best effort, keep last 1: health, views, plans
  Journal,   // reliable, transient local, keep last kJournalDepth: a late joiner
             // (a restarted planner) gets the recent history, in order (merges)
  Operator,  // as Commands, but a sample the writer could not deliver within 0.5 s
             // is dropped (lifespan): an override queued during a cut link
             // is not applied late when the link returns
};

/// A topic as the system declares it, once (engram/runtime/topics.hpp):
/// its name, its sample type and the QoS preset its writers use.
template <class T>
struct Topic {
  const char* name;
  QosPreset qos;
  /// The programs that write and read it, space-separated (the picture of
  /// docs/architecture.md is drawn from these; engram-topology --check
  /// holds them against the sources).
  const char* writers = "";
  const char* readers = "";
};

/// The QoS of a preset. Not real-time safe. Data sharing is off in both:
/// Fast DDS 2.9 turns it on by itself for bounded types between processes
/// of one host (every engram type is bounded), and with it the clustering
/// could stop receiving camera/frame for good while readers came and went
/// (tests/bench/reader_churn.sh). The SHM transport of config/dds/*.xml
/// carries those samples instead.
dds::DataWriterQos writer_qos(QosPreset p);
dds::DataReaderQos reader_qos(QosPreset p);

struct ParticipantState;

/// A reader as the link healer sees it (engram/runtime/link_health.hpp):
/// what it has heard, whether it is matched, and a way to make it anew.
class WatchedReader {
 public:
  virtual ~WatchedReader() = default;
  virtual const std::string& link_topic() const = 0;
  /// Samples that arrived (accepted or not). Any thread.
  virtual std::uint64_t link_received() const noexcept = 0;
  /// Matched writers. Not real-time safe.
  virtual int link_matched() const = 0;
  /// Not real-time safe (the health thread): deletes the DataReader and
  /// creates it again on the same topic with the same QoS; samples already
  /// queued stay for the consumer, which goes on undisturbed.
  virtual Status link_reopen() = 0;
};

/// A writer's count of samples written, for health/NAME's `published`.
struct WrittenCount {
  std::string topic;
  const std::atomic<std::uint64_t>* count;
};

/// Test hook (fault injection): the first N readers this process opens on
/// TOPIC hear nothing, as a link that Fast DDS matched but left silent.
/// From ENGRAM_FAULT_SILENT="TOPIC[:N][,TOPIC[:N]...]" (N default 1). Not
/// real-time safe (open time).
bool fault_silent_open(const std::string& topic);

/// A DomainParticipant from `profile` in `xml_file`, with one publisher and
/// one subscriber. Not real-time safe.
class Participant {
 public:
  /// Loads the XML (once per process per file) and creates the participant.
  /// An empty xml_file uses Fast DDS defaults. Errors have code 1.
  /// With `security` enabled, its files are checked first (an error names
  /// the file and the reason) and the participant is created with the nine
  /// DDS Security properties; it never starts without them.
  /// `robot` is the DDS partition of its publisher and subscriber: a
  /// robot's name (robot_name_problem), "*" for every robot (readers only),
  /// or empty for the default partition. `listener` (it must outlive the
  /// participant) hears participants come and go.
  static Result<Participant> create(const std::string& xml_file, const std::string& profile,
                                    const std::string& name, int domain = 0, const SecurityConfig& security = {},
                                    const std::string& robot = {}, dds::DomainParticipantListener* listener = nullptr);
  Participant() = default;
  bool valid() const { return state_ != nullptr; }
  dds::DomainParticipant* raw() const;
  /// Not real-time safe. Moves the publisher and subscriber to partition
  /// `robot` (as create's `robot`); call before any writer or reader is made.
  Status set_robot(const std::string& robot);
  /// The partition its entities are in (empty: the default one).
  const std::string& robot() const;
  /// Publisher and subscriber QoS in that partition, for entities made on raw().
  dds::PublisherQos publisher_qos() const;
  dds::SubscriberQos subscriber_qos() const;
  /// Finds or creates the topic and registers T's type.
  template <typename T>
  Result<dds::Topic*> topic(const std::string& name);
  /// Drops this handle; the participant goes when the last entity does.
  void reset() { state_.reset(); }
  /// Its registry of writers' counts and readers (ParticipantState::links_mutex
  /// guards them); nullptr when not created. Not real-time safe.
  ParticipantState* state() const { return state_.get(); }

 private:
  template <typename T>
  friend class Writer;
  template <typename T>
  friend class Reader;
  Result<dds::Topic*> topic_impl(const std::string& name, dds::TypeSupport type);
  std::shared_ptr<ParticipantState> state_;
};

struct ParticipantState {
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  std::mutex mutex;  // topic creation only (configure time)
  std::string identity;  // DDS Security identity; empty when security is off
  std::string robot;     // the partition of its publisher and subscriber
  // Every writer's count and every reader, for health and the link healer
  // (registered at open, removed at close; never touched by a loop).
  std::mutex links_mutex;
  std::vector<WrittenCount> written;
  std::vector<WatchedReader*> readers;
  void add_writer(const std::string& topic, const std::atomic<std::uint64_t>* c) {
    std::lock_guard<std::mutex> lock(links_mutex);
    written.push_back({topic, c});
  }
  void remove_writer(const std::atomic<std::uint64_t>* c) {
    std::lock_guard<std::mutex> lock(links_mutex);
    std::erase_if(written, [c](const WrittenCount& w) { return w.count == c; });
  }
  void add_reader(WatchedReader* r) {
    std::lock_guard<std::mutex> lock(links_mutex);
    readers.push_back(r);
  }
  void remove_reader(WatchedReader* r) {
    std::lock_guard<std::mutex> lock(links_mutex);
    std::erase(readers, r);
  }
  ~ParticipantState();
  /// Why an entity could not be made, for messages.
  std::string refusal(const char* what, const std::string& topic) const {
    if (identity.empty()) return std::string("cannot create ") + what + " for " + topic;
    return std::string("cannot create ") + what + " for " + topic + ": DDS Security refused it (identity '" + identity +
           "' is not granted to " + (what[4] == 'W' ? "publish" : "subscribe to") + " " + topic +
           (robot.empty() ? std::string() : " in partition '" + robot + "'") + " in its permissions)";
  }
};

template <typename T>
Result<dds::Topic*> Participant::topic(const std::string& name) {
  return topic_impl(name, dds::TypeSupport(new typename TopicTraits<T>::PubSubType()));
}

template <typename T>
class Writer {
 public:
  Writer() = default;
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  ~Writer() { close(); }

  /// Not real-time safe. `outbox` > 0 enables publish() with that many
  /// preallocated slots, each given to `prepare` (reserve capacity there).
  /// Not real-time safe. A declared topic, with its own QoS.
  Status open(Participant& p, const Topic<T>& t, std::size_t outbox = 0, const std::function<void(T&)>& prepare = {}) {
    return open(p, t.name, t.qos, outbox, prepare);
  }
  Status open(Participant& p, const std::string& topic_name, QosPreset preset, std::size_t outbox = 0,
              const std::function<void(T&)>& prepare = {}) {
    auto topic = p.topic<T>(topic_name);
    if (!topic) return topic.error();
    state_ = p.state_;
    writer_ = state_->publisher->create_datawriter(*topic, writer_qos(preset));
    if (!writer_) return make_error(state_->refusal("DataWriter", topic_name));
    topic_name_ = topic_name;
    state_->add_writer(topic_name_, &written_);
    if (outbox > 0) {
      outbox_ = std::make_unique<SlotQueue<T>>(outbox, prepare);
      running_.store(true);
      sender_ = std::thread([this] { send_loop(); });
    }
    return {};
  }

  /// Not real-time safe: the DDS write (may block on a reliable topic).
  bool write(const T& sample) {
    if (!writer_) return false;
    const bool ok = writer_->write(const_cast<T*>(&sample));
    if (ok) written_.fetch_add(1, std::memory_order_relaxed);
    return ok;
  }

  /// Real-time safe: copies into the outbox (no allocation once the slot has
  /// the capacity) and wakes the sender. False (and counted) when full.
  bool publish(const T& sample) noexcept {
    T* slot = outbox_ ? outbox_->acquire() : nullptr;
    if (!slot) {
      drops_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    *slot = sample;
    outbox_->commit();
    wake_.post();
    return true;
  }
  /// Real-time safe: fill a slot in place, then commit_publish(). nullptr when full.
  T* begin_publish() noexcept {
    T* slot = outbox_ ? outbox_->acquire() : nullptr;
    if (!slot) drops_.fetch_add(1, std::memory_order_relaxed);
    return slot;
  }
  void commit_publish() noexcept {
    outbox_->commit();
    wake_.post();
  }

  std::uint64_t drops() const noexcept { return drops_.load(std::memory_order_relaxed); }
  std::uint64_t failed_writes() const noexcept { return failed_.load(std::memory_order_relaxed); }
  /// Samples handed to DDS. Any thread.
  std::uint64_t written() const noexcept { return written_.load(std::memory_order_relaxed); }
  /// Number of matched readers. Not real-time safe.
  int matched() const {
    dds::PublicationMatchedStatus st;
    if (!writer_ || writer_->get_publication_matched_status(st) != ReturnCode_t::RETCODE_OK) return 0;
    return st.current_count;
  }
  dds::DataWriter* raw() const { return writer_; }

  /// Not real-time safe. Stops the sender (flushing the outbox) and deletes the writer.
  void close() {
    if (sender_.joinable()) {
      running_.store(false);
      wake_.post();
      sender_.join();
    }
    if (writer_ && state_) {
      state_->remove_writer(&written_);
      state_->publisher->delete_datawriter(writer_);
    }
    writer_ = nullptr;
    outbox_.reset();
    state_.reset();
  }

 private:
  void send_loop() {
    for (;;) {
      wake_.wait_for(100'000'000);
      while (T* s = outbox_->front()) {
        if (!writer_->write(s)) failed_.fetch_add(1, std::memory_order_relaxed);
        else written_.fetch_add(1, std::memory_order_relaxed);
        outbox_->pop();
      }
      if (!running_.load()) break;
    }
  }

  std::shared_ptr<ParticipantState> state_;
  dds::DataWriter* writer_ = nullptr;
  std::string topic_name_;
  std::unique_ptr<SlotQueue<T>> outbox_;
  Wakeup wake_;
  std::thread sender_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> drops_{0};
  std::atomic<std::uint64_t> failed_{0};
  std::atomic<std::uint64_t> written_{0};
};

enum class Delivery : std::uint8_t { Queue, Latest };

/// Which DataWriter a sample came from (its publication handle).
struct Origin {
  std::array<std::uint8_t, 16> handle{};
  bool operator==(const Origin&) const = default;
};

template <typename T>
class Reader : private dds::DataReaderListener, public WatchedReader {
 public:
  using Validator = std::function<bool(const T&)>;

  Reader() = default;
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  ~Reader() override { close(); }

  /// Not real-time safe. Delivery::Queue keeps every sample (up to
  /// `capacity`); Delivery::Latest keeps only the newest. `validator`
  /// (listener thread) rejects samples with impossible values. `prepare`
  /// runs on every preallocated sample (reserve capacity there).
  /// Not real-time safe. A declared topic, with its writers' QoS.
  Status open(Participant& p, const Topic<T>& t, Delivery delivery, std::size_t capacity = 16, Validator validator = {},
              const std::function<void(T&)>& prepare = {}) {
    return open(p, t.name, t.qos, delivery, capacity, std::move(validator), prepare);
  }
  Status open(Participant& p, const std::string& topic_name, QosPreset preset, Delivery delivery,
              std::size_t capacity = 16, Validator validator = {}, const std::function<void(T&)>& prepare = {}) {
    auto topic = p.topic<T>(topic_name);
    if (!topic) return topic.error();
    state_ = p.state_;
    validator_ = std::move(validator);
    if (delivery == Delivery::Queue) {
      queue_ = std::make_unique<SlotQueue<T>>(capacity, prepare);
      origins_.assign(capacity, Origin{});
    }
    else mailbox_ = std::make_unique<Mailbox<T>>(prepare);
    if (prepare) prepare(scratch_);
    topic_ = *topic;
    topic_name_ = topic_name;
    qos_ = reader_qos(preset);
    silent_.store(fault_silent_open(topic_name_));
    dds::DataReader* r = state_->subscriber->create_datareader(topic_, qos_, this);
    if (!r) return make_error(state_->refusal("DataReader", topic_name));
    reader_.store(r);
    state_->add_reader(this);
    return {};
  }

  // ---- the link healer's side (WatchedReader; not real-time safe) ----
  const std::string& link_topic() const override { return topic_name_; }
  std::uint64_t link_received() const noexcept override { return received(); }
  int link_matched() const override { return matched(); }
  Status link_reopen() override {
    dds::DataReader* old = reader_.exchange(nullptr);
    if (!old || !state_) return make_error("reader " + topic_name_ + " is not open");
    old->set_listener(nullptr);
    state_->subscriber->delete_datareader(old);
    // One producer at a time: a callback of the old reader still running
    // finishes before the new reader can call.
    while (in_listener_.load(std::memory_order_acquire) != 0) std::this_thread::yield();
    silent_.store(fault_silent_open(topic_name_));
    dds::DataReader* r = state_->subscriber->create_datareader(topic_, qos_, this);
    if (!r) return make_error(state_->refusal("DataReader", topic_name_));
    reader_.store(r);
    reopened_.fetch_add(1, std::memory_order_relaxed);
    return {};
  }
  /// Times link_reopen() made the reader anew. Any thread.
  std::uint64_t reopened() const noexcept { return reopened_.load(std::memory_order_relaxed); }

  // ---- consumer side (one thread; real-time safe) ----

  /// Latest delivery: swaps in the newest sample. Real-time safe.
  ReadStatus read_latest() noexcept {
    const ReadStatus st = mailbox_->read();
    if (st == ReadStatus::NewData) taken_.fetch_add(1, std::memory_order_relaxed);
    return st;
  }
  /// Latest delivery: accepted samples a newer one replaced before the
  /// consumer read them (what a burst costs; by design, counted). Any thread.
  std::uint64_t superseded() const noexcept {
    const std::uint64_t accepted = received() - rejected(), taken = taken_.load(std::memory_order_relaxed);
    return accepted > taken ? accepted - taken : 0;
  }
  /// Latest delivery: the sample read_latest() left. Real-time safe.
  const T& latest() const noexcept { return mailbox_->value(); }
  /// Queue delivery: oldest sample or nullptr. Real-time safe.
  T* front() noexcept { return queue_->front(); }
  /// Queue delivery: the writer front() came from. Real-time safe.
  const Origin& front_origin() const noexcept { return origins_[queue_->index_of(queue_->front())]; }
  /// Queue delivery: samples waiting. Real-time safe (consumer side).
  std::size_t queued() const noexcept { return queue_->size(); }
  /// Queue delivery: releases front(). Real-time safe.
  void pop() noexcept { queue_->pop(); }

  /// Not real-time safe: waits until a sample arrives or the timeout passes.
  bool wait(std::int64_t timeout_ns) { return wake_.wait_for(timeout_ns); }

  std::uint64_t received() const noexcept { return received_.load(std::memory_order_relaxed); }
  std::uint64_t drops() const noexcept { return drops_.load(std::memory_order_relaxed); }
  std::uint64_t rejected() const noexcept { return rejected_.load(std::memory_order_relaxed); }
  /// Not real-time safe; call before samples flow (in on_configure). Every
  /// accepted sample then releases a cycle of `loop` (a no-op unless its
  /// release is Data).
  void release_loop(PeriodicLoop* loop) noexcept { loop_.store(loop, std::memory_order_release); }
  /// Not real-time safe.
  int matched() const {
    dds::SubscriptionMatchedStatus st;
    dds::DataReader* r = reader_.load();
    if (!r || r->get_subscription_matched_status(st) != ReturnCode_t::RETCODE_OK) return 0;
    return st.current_count;
  }

  /// Not real-time safe. Deletes the reader (the listener is not called after).
  void close() {
    dds::DataReader* r = reader_.exchange(nullptr);
    if (state_) state_->remove_reader(this);
    if (r && state_) {
      r->set_listener(nullptr);
      state_->subscriber->delete_datareader(r);
    }
    state_.reset();
  }

 private:
  struct InListener {
    std::atomic<int>& n;
    explicit InListener(std::atomic<int>& c) : n(c) { n.fetch_add(1, std::memory_order_acq_rel); }
    ~InListener() { n.fetch_sub(1, std::memory_order_acq_rel); }
  };
  void on_data_available(dds::DataReader* r) override {
    const InListener busy(in_listener_);
    dds::SampleInfo info;
    if (silent_.load(std::memory_order_relaxed)) {  // fault injection: the link hears nothing
      while (r->take_next_sample(&scratch_, &info) == ReturnCode_t::RETCODE_OK) {
      }
      return;
    }
    for (;;) {
      T* dst = mailbox_ ? &mailbox_->back() : queue_->acquire();
      if (!dst) {
        // Queue full: take into scratch so the sample leaves DDS, and count it.
        dst = &scratch_;
      }
      if (r->take_next_sample(dst, &info) != ReturnCode_t::RETCODE_OK) return;
      if (!info.valid_data) continue;
      received_.fetch_add(1, std::memory_order_relaxed);
      if (validator_ && !validator_(*dst)) {
        rejected_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      if (dst == &scratch_) {
        drops_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      if (mailbox_) {
        mailbox_->publish();
      } else {
        auto& o = origins_[queue_->index_of(dst)].handle;
        for (std::size_t i = 0; i < o.size(); ++i) o[i] = info.publication_handle.value[i];
        queue_->commit();
      }
      wake_.post();
      if (PeriodicLoop* l = loop_.load(std::memory_order_acquire)) l->trigger();
    }
  }

  std::shared_ptr<ParticipantState> state_;
  std::atomic<dds::DataReader*> reader_{nullptr};
  dds::Topic* topic_ = nullptr;
  std::string topic_name_;
  dds::DataReaderQos qos_;
  std::atomic<bool> silent_{false};
  std::atomic<int> in_listener_{0};
  std::atomic<std::uint64_t> reopened_{0};
  std::unique_ptr<SlotQueue<T>> queue_;
  std::unique_ptr<Mailbox<T>> mailbox_;
  std::vector<Origin> origins_;  // per queue slot, written before its commit
  T scratch_{};
  Validator validator_;
  Wakeup wake_;
  std::atomic<PeriodicLoop*> loop_{nullptr};
  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::uint64_t> taken_{0};
  std::atomic<std::uint64_t> drops_{0};
  std::atomic<std::uint64_t> rejected_{0};
};

}  // namespace engram::rt
