#include "engram/runtime/link_health.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <atomic>
#include <map>
#include <sstream>

#include "engram/runtime/topics.hpp"

namespace engram::rt {

LinkJudge::Verdict LinkJudge::judge(std::uint64_t received, std::uint64_t written, std::int64_t now_ns) noexcept {
  if (!started_ || received != last_received_) {
    const bool first = !started_;
    started_ = true;
    last_received_ = received;
    base_written_ = written;
    since_ns_ = now_ns;
    return first ? Verdict::Quiet : Verdict::Hearing;
  }
  if (written < base_written_) base_written_ = written;  // a writer started again: its count began anew
  if (written - base_written_ >= samples_ && now_ns - since_ns_ >= after_ns_) return Verdict::Silent;
  return Verdict::Quiet;
}

void LinkJudge::restart(std::uint64_t written, std::int64_t now_ns, std::int64_t after_ns) noexcept {
  if (after_ns >= 0) after_ns_ = after_ns;
  base_written_ = written;
  since_ns_ = now_ns;
}

namespace {

// The programs that publish health/NAME (the components); the others that
// write topics (the console, the web console, the demo operator) say
// nothing of what they wrote, so their links are not judged.
constexpr const char* kHealthPrograms[] = {"camera", "clustering", "planner", "actuator", "ros2_bridge"};

std::vector<std::string> health_writers_of(const std::string& topic, const std::string& self) {
  std::vector<std::string> out;
  for (const auto& t : topics::kAll) {
    if (topic != t.name) continue;
    std::istringstream in(t.writers);
    for (std::string w; in >> w;) {
      const bool has_health = std::find(std::begin(kHealthPrograms), std::end(kHealthPrograms), w) != std::end(kHealthPrograms);
      if (has_health && w != self) out.push_back(w);
    }
  }
  return out;
}

struct Watched {
  WatchedReader* reader;
  std::vector<std::string> writers;
  LinkJudge judge;
  int recreated = 0;  // times recreated while silent since
  std::int64_t recreated_ns = 0;
};

// A health link, watched by time: a live component publishes every
// health.period_s, so one that is matched and heard nothing for long is silent.
struct Liveness {
  std::uint64_t last_received = 0;
  std::int64_t last_ns = 0;   // when it last heard (or was made)
  std::int64_t pause_ns = 0;  // before recreating it again
  // True when `r` should be recreated now (and then waits twice as long).
  bool silent(WatchedReader& r, std::int64_t now_ns, std::int64_t after_ns) {
    if (const std::uint64_t got = r.link_received(); got != last_received || last_ns == 0) {
      last_received = got;
      last_ns = now_ns;
      pause_ns = 3 * after_ns;
      return false;
    }
    if (r.link_matched() <= 0 || now_ns - last_ns < pause_ns) return false;
    return true;
  }
  void recreated(std::int64_t now_ns) {
    last_ns = now_ns;
    pause_ns = std::min<std::int64_t>(2 * pause_ns, 300'000'000'000);
  }
};

struct HealthLink {
  std::string program;
  std::unique_ptr<Reader<msg::Health>> reader;
  std::map<std::string, std::uint64_t> counts;  // per topic, as its last sample said
  bool seen = false;
  Liveness live;
};

// A health reader of the owner's own (a tool's), watched by time only.
struct OwnHealth {
  WatchedReader* reader;
  Liveness live;
};

}  // namespace

struct LinkHealer::State {
  Options o;
  std::string who;
  ParticipantState* ps = nullptr;
  std::vector<Watched> links;
  std::vector<HealthLink> health;
  std::vector<OwnHealth> own_health;
  std::atomic<std::uint64_t> heals{0};
  bool started = false;
};

LinkHealer::LinkHealer() : s_(std::make_unique<State>()) {}
LinkHealer::~LinkHealer() { close(); }

void LinkHealer::open(Participant& p, const std::string& self, const Options& o, const std::string& who) {
  s_->o = o;
  s_->who = who;
  s_->ps = p.state();
  if (!o.enabled || !s_->ps) return;
  const auto after_ns = static_cast<std::int64_t>(o.after_s * 1e9);
  std::vector<std::string> programs;
  {
    std::lock_guard<std::mutex> lock(s_->ps->links_mutex);
    for (WatchedReader* r : s_->ps->readers) {
      if (r->link_topic().rfind("health/", 0) == 0) {
        s_->own_health.push_back({r, {}});
        continue;
      }
      auto writers = health_writers_of(r->link_topic(), self);
      if (writers.empty()) continue;
      for (const auto& w : writers)
        if (std::find(programs.begin(), programs.end(), w) == programs.end()) programs.push_back(w);
      s_->links.push_back({r, std::move(writers), LinkJudge(after_ns, o.samples)});
    }
  }
  for (const auto& w : programs) {
    HealthLink h;
    h.program = w;
    h.reader = std::make_unique<Reader<msg::Health>>();
    const auto st = h.reader->open(p, "health/" + w, QosPreset::Status, Delivery::Latest, 1, {},
                                   [](msg::Health& m) { m.published().reserve(msg::MAX_PUBLISHED); });
    if (!st) {
      fmt::print(stderr, "{}: link healing: cannot watch health/{}: {}; its links are not judged\n", who, w, st.error().message);
      continue;
    }
    s_->health.push_back(std::move(h));
  }
}

LinkHealer::Outcome LinkHealer::check(std::int64_t now_ns, std::string& why) {
  State& s = *s_;
  if (!s.o.enabled || !s.ps) return Outcome::Fine;
  const auto after_ns = static_cast<std::int64_t>(s.o.after_s * 1e9);
  auto recreate_by_time = [&s](WatchedReader& r, Liveness& l, std::int64_t now) {
    fmt::print(stderr, "{}: link {}: {} matched writer(s), nothing heard for {:.1f} s; recreating the reader\n", s.who,
               r.link_topic(), r.link_matched(), static_cast<double>(now - l.last_ns) / 1e9);
    if (auto st = r.link_reopen(); !st)
      fmt::print(stderr, "{}: link {}: cannot recreate the reader: {}\n", s.who, r.link_topic(), st.error().message);
    else s.heals.fetch_add(1, std::memory_order_relaxed);
    l.recreated(now);
  };
  // What each writer says it wrote; a health link silent while matched is made anew.
  for (HealthLink& h : s.health) {
    if (h.reader->read_latest() == ReadStatus::NewData) {
      h.seen = true;
      h.counts.clear();
      for (const auto& pub : h.reader->latest().published()) h.counts[pub.topic().to_string()] = pub.count();
    }
    if (h.live.silent(*h.reader, now_ns, after_ns)) recreate_by_time(*h.reader, h.live, now_ns);
  }
  std::lock_guard<std::mutex> lock(s.ps->links_mutex);  // a reader closing meanwhile waits
  for (auto it = s.own_health.begin(); it != s.own_health.end();) {
    if (std::find(s.ps->readers.begin(), s.ps->readers.end(), it->reader) == s.ps->readers.end()) {
      it = s.own_health.erase(it);
      continue;
    }
    if (it->live.silent(*it->reader, now_ns, after_ns)) recreate_by_time(*it->reader, it->live, now_ns);
    ++it;
  }
  for (auto it = s.links.begin(); it != s.links.end();) {
    if (std::find(s.ps->readers.begin(), s.ps->readers.end(), it->reader) == s.ps->readers.end()) {
      it = s.links.erase(it);  // closed by its component
      continue;
    }
    Watched& w = *it++;
    std::uint64_t written = 0;
    bool any_seen = false;
    for (const auto& name : w.writers)
      for (const HealthLink& h : s.health)
        if (h.program == name && h.seen) {
          any_seen = true;
          if (auto c = h.counts.find(w.reader->link_topic()); c != h.counts.end()) written += c->second;
        }
    if (!any_seen) continue;  // no writer has said what it wrote: nothing to judge by
    const std::uint64_t received = w.reader->link_received();
    switch (w.judge.judge(received, written, now_ns)) {
      case LinkJudge::Verdict::Hearing:
        if (w.recreated) {
          fmt::print(stderr, "{}: link {}: healed (a sample came {:.1f} s after the reader was recreated)\n", s.who,
                     w.reader->link_topic(), static_cast<double>(now_ns - w.recreated_ns) / 1e9);
          w.recreated = 0;
        }
        break;
      case LinkJudge::Verdict::Quiet:
        break;
      case LinkJudge::Verdict::Silent: {
        const int matched = w.reader->link_matched();
        const std::string what =
            fmt::format("{} matched writer(s), nothing heard for {:.1f} s while the writers wrote {} sample(s)", matched,
                        static_cast<double>(w.judge.quiet_ns(now_ns)) / 1e9, w.judge.written_meanwhile(written));
        if (w.recreated && s.o.escalate) {
          why = fmt::format("link {} stayed silent after its reader was recreated ({}); exiting {} to be started again with a new participant",
                            w.reader->link_topic(), what, kExitLinkSilent);
          return Outcome::Restart;
        }
        fmt::print(stderr, "{}: link {}: {}; recreating the reader\n", s.who, w.reader->link_topic(), what);
        if (auto st = w.reader->link_reopen(); !st) {
          why = fmt::format("link {} is silent ({}) and its reader cannot be recreated: {}", w.reader->link_topic(), what,
                            st.error().message);
          return Outcome::Restart;
        }
        s.heals.fetch_add(1, std::memory_order_relaxed);
        if (!w.recreated) w.recreated_ns = now_ns;
        ++w.recreated;
        // A tool tries again, after twice as long each time.
        w.judge.restart(written, now_ns, after_ns << std::min(w.recreated - 1, 6));
        break;
      }
    }
  }
  return Outcome::Fine;
}

std::uint64_t LinkHealer::heals() const noexcept { return s_->heals.load(std::memory_order_relaxed); }

void LinkHealer::close() {
  if (!s_) return;
  s_->health.clear();  // each reader closes itself
  s_->links.clear();
  s_->own_health.clear();
}

void fill_published(Participant& p, msg::Health& h) {
  h.published().clear();
  ParticipantState* ps = p.state();
  if (!ps) return;
  std::lock_guard<std::mutex> lock(ps->links_mutex);
  for (const WrittenCount& w : ps->written) {
    if (h.published().size() >= msg::MAX_PUBLISHED) break;
    msg::TopicCount pub;
    pub.topic(w.topic);
    pub.count(w.count->load(std::memory_order_relaxed));
    h.published().push_back(pub);
  }
}

}  // namespace engram::rt
