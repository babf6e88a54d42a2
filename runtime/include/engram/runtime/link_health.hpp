#pragma once
// Links that heal themselves.
//
// With DDS Security, Fast DDS 2.9.1 leaves about one secure start in ten
// with a link that never delivers: the reader is matched (or, less often,
// not even matched) and hears nothing while its writer writes. A component
// notices it from the writer's own word: health/NAME lists, per topic, how
// many samples each component has written (Health::published). When one of
// the component's readers has heard nothing for `after_s` while the
// components that write its topic wrote at least `samples` on it, the
// healer recreates that reader: a new endpoint match and, with security, a
// new exchange of keys. If the same link is silent again after that, the
// component exits with code 4 (kExitLinkSilent), so that its supervisor
// (systemd's Restart=on-failure, or engram-launch) starts it again with a
// new participant; a restart loses nothing (the memory, the chain and the
// mode are saved, merges are a journal).
//
// The health links themselves are watched by time: a health reader that is
// matched yet has heard nothing for three times `after_s` is recreated
// (with a growing pause), since a live component publishes its health every
// health.period_s. Nothing here runs in a loop body.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engram/runtime/dds.hpp"
#include "engram/runtime/result.hpp"

namespace engram::rt {

/// The exit code of a component whose link stayed silent after its reader
/// was recreated: start it again, with a new participant.
inline constexpr int kExitLinkSilent = 4;

/// One link's judgement from counts alone (no DDS; unit tested). Real-time
/// safe (no allocation), though it is only called from the health thread.
class LinkJudge {
 public:
  enum class Verdict : std::uint8_t {
    Hearing,  // a sample arrived since the last judgement
    Quiet,    // nothing arrived, but the writers did not write enough, or not for long
    Silent,   // nothing arrived for after_ns while the writers wrote `samples` or more
  };
  LinkJudge(std::int64_t after_ns, std::uint64_t samples) : after_ns_(after_ns), samples_(samples) {}
  /// `received`: the reader's arrivals so far; `written`: the sum of what
  /// its writers last said they wrote on the topic; `now_ns`: monotonic.
  Verdict judge(std::uint64_t received, std::uint64_t written, std::int64_t now_ns) noexcept;
  /// Evidence starts again from now (after the reader was made anew),
  /// silence counting after `after_ns` when given (>= 0).
  void restart(std::uint64_t written, std::int64_t now_ns, std::int64_t after_ns = -1) noexcept;
  /// How long it has heard nothing, and what the writers wrote meanwhile.
  std::int64_t quiet_ns(std::int64_t now_ns) const noexcept { return started_ ? now_ns - since_ns_ : 0; }
  std::uint64_t written_meanwhile(std::uint64_t written) const noexcept { return written - base_written_; }

 private:
  std::int64_t after_ns_;
  std::uint64_t samples_;
  bool started_ = false;
  std::uint64_t last_received_ = 0, base_written_ = 0;
  std::int64_t since_ns_ = 0;
};

/// Watches one component's readers and heals them. Not real-time safe.
class LinkHealer {
 public:
  struct Options {
    bool enabled = true;
    double after_s = 3.0;       // silence that counts, once the writers wrote...
    std::uint64_t samples = 3;  // ...at least this many samples on the topic
    /// A component (true) asks for a new participant when a recreated
    /// reader stays silent (check() says Restart); a tool (false) recreates
    /// it again, waiting twice as long each time.
    bool escalate = true;
  };
  enum class Outcome : std::uint8_t { Fine, Restart };

  LinkHealer();
  ~LinkHealer();
  LinkHealer(const LinkHealer&) = delete;
  LinkHealer& operator=(const LinkHealer&) = delete;

  /// Not real-time safe. Watches the readers open on `p` now (call after
  /// on_configure), and opens health/W for each component W that writes
  /// what they read (engram/runtime/topics.hpp), other than `self`. A
  /// health reader that cannot be made is left out, with a line on stderr.
  /// Health readers of its own that `p` has are watched by time, as the
  /// healer's.
  /// `who` prefixes its log lines ("engram-actuator").
  void open(Participant& p, const std::string& self, const Options& o, const std::string& who);
  /// Not real-time safe (the health thread, once per health period).
  /// Recreates silent readers and logs why; Restart (with `why`) when a
  /// link stayed silent after its reader was recreated.
  Outcome check(std::int64_t now_ns, std::string& why);
  /// Readers recreated so far. Any thread.
  std::uint64_t heals() const noexcept;
  /// Not real-time safe. Closes its health readers.
  void close();

 private:
  struct State;
  std::unique_ptr<State> s_;
};

/// Health's `published` list from a participant's writers (their counts
/// now). Not real-time safe (locks the registry; the health thread).
void fill_published(Participant& p, msg::Health& h);

}  // namespace engram::rt
