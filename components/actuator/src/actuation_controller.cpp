#include "engram/actuator/actuation_controller.hpp"

#include <algorithm>

#include "engram/planner/policy.hpp"

namespace engram::actuator {

std::uint64_t& ActuationController::last_seq_of(const WriterId& w) noexcept {
  WriterSeq* oldest = &writers_[0];
  for (WriterSeq& e : writers_) {
    if (e.used > 0 && e.writer == w) {
      e.used = ++writer_clock_;
      return e.seq;
    }
    if (e.used < oldest->used) oldest = &e;
  }
  *oldest = WriterSeq{w, 0, ++writer_clock_};
  return oldest->seq;
}

bool ActuationController::offer(const Command& c) noexcept {
  std::uint64_t& last = last_seq_of(c.writer);
  if (c.seq <= last) {
    rejected_.fetch_add(1, std::memory_order_relaxed);  // duplicate or out of order
    return false;
  }
  last = c.seq;
  newest_ = c;
  have_newest_ = true;
  return true;
}

void ActuationController::emit(const Command& c, bool done, bool watchdog, bool fault, std::int64_t wall_ns,
                               bool applied) noexcept {
  if (out_.state_count >= out_.states.size()) return;
  StateOut& s = out_.states[out_.state_count++];
  s = StateOut{};
  s.command_seq = c.seq;
  s.action = c.action;
  s.source = c.source;
  s.done = done;
  s.watchdog_stop = watchdog;
  s.fault = fault;
  s.frame_seq = c.frame_seq;
  s.frame_stamp_ns = c.frame_stamp_ns;
  s.applied_ns = applied ? applied_wall_ns_ : 0;
  s.stamp_ns = wall_ns;
  s.rejected = rejected_.load(std::memory_order_relaxed);
  if (!watchdog && applied) applied_.fetch_add(1, std::memory_order_relaxed);
}

const StepOut& ActuationController::step(std::int64_t now_ns, std::int64_t wall_ns) noexcept {
  out_ = StepOut{};
  if (have_newest_ && cfg_.max_age_ns > 0 && newest_.action != planner::Action::Stop && newest_.decided_ns > 0 &&
      wall_ns - newest_.decided_ns > cfg_.max_age_ns) {
    // Too old to act on: the world moved on since it was decided. Refused
    // without touching what runs; the watchdog goes on counting.
    have_newest_ = false;
    stale_.fetch_add(1, std::memory_order_relaxed);
    rejected_.fetch_add(1, std::memory_order_relaxed);
    emit(newest_, true, false, true, wall_ns, false);
  }
  if (have_newest_) {
    have_newest_ = false;
    last_valid_ns_ = now_ns;
    last_seq_ = newest_.seq;
    tripped_.store(false, std::memory_order_relaxed);
    applied_wall_ns_ = wall_ns;
    running_ = newest_;
    running_since_ns_ = now_ns;
    last_progress_ns_ = now_ns;
    out_.applied = true;
    if (driver_.write(running_.action, now_ns)) {
      pending_ = true;
    } else {
      pending_ = false;  // refused: the action is over, with a fault
      faults_.fetch_add(1, std::memory_order_relaxed);
      emit(running_, true, false, true, wall_ns);
    }
    // Frame to wheel: the first command made from each frame. A planner
    // that decides again from the same percept (a stop while it waits,
    // say) adds no new latency sample: its frame is not new.
    if (running_.frame_stamp_ns > 0 && running_.frame_seq != last_e2e_frame_) {
      last_e2e_frame_ = running_.frame_seq;
      e2e_.record(wall_ns - running_.frame_stamp_ns);
      // Per hop, where the stamps are there and in order (a stage that
      // does not stamp, or clocks that disagree across hosts, leave gaps).
      const std::int64_t t[kHops + 1] = {running_.frame_stamp_ns, running_.frame_taken_ns, running_.percept_published_ns,
                                         running_.percept_taken_ns, running_.decided_ns, wall_ns};
      for (std::size_t h = 0; h < kHops; ++h)
        if (t[h] > 0 && t[h + 1] >= t[h]) hops_[h].record(t[h + 1] - t[h]);
    }
  }
  const DriveState drive = driver_.read(now_ns);  // every cycle, as the interface promises
  if (pending_) {
    switch (drive) {
      case DriveState::Idle:
      case DriveState::Done:
        pending_ = false;
        if (cfg_.max_action_ns > 0) last_valid_ns_ = std::max(last_valid_ns_, now_ns);  // the planner's turn again
        emit(running_, true, false, false, wall_ns);
        if (out_.state_count > 0) {
          StateOut& s = out_.states[out_.state_count - 1];
          s.has_odometry = driver_.odometry(s.odometry);
        }
        break;
      case DriveState::Fault:
        pending_ = false;
        driver_.stop();
        faults_.fetch_add(1, std::memory_order_relaxed);
        emit(running_, true, false, true, wall_ns);
        break;
      case DriveState::Moving:
        if (cfg_.max_action_ns > 0 && now_ns - running_since_ns_ > cfg_.max_action_ns) {
          pending_ = false;  // the body never said it was done: stop it
          driver_.stop();
          faults_.fetch_add(1, std::memory_order_relaxed);
          overruns_.fetch_add(1, std::memory_order_relaxed);
          emit(running_, true, false, true, wall_ns);
          last_valid_ns_ = std::max(last_valid_ns_, now_ns);
          break;
        }
        if (cfg_.progress_ns > 0 && now_ns - last_progress_ns_ >= cfg_.progress_ns) {
          last_progress_ns_ = now_ns;
          emit(running_, false, false, false, wall_ns);  // still at it
        }
        out_.poll_again_ns = now_ns + cfg_.poll_ns;
        break;
    }
  }
  // A bounded action still running is the planner waiting for its outcome, not silence.
  const bool waiting = pending_ && cfg_.max_action_ns > 0;
  if (!waiting && !tripped_.load(std::memory_order_relaxed) && now_ns - last_valid_ns_ > cfg_.watchdog_ns) {
    tripped_.store(true, std::memory_order_relaxed);
    driver_.stop();
    pending_ = false;
    watchdog_stops_.fetch_add(1, std::memory_order_relaxed);
    Command stop;
    stop.seq = last_seq_;
    stop.action = planner::Action::Stop;
    stop.source = static_cast<std::uint8_t>(planner::Source::Stop);
    emit(stop, true, true, false, wall_ns);
  }
  return out_;
}

}  // namespace engram::actuator
