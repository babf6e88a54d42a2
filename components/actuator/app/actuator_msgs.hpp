#pragma once
// engram-actuator's glue between the topic types and ActuationController.
// Real-time safe (small fixed-size types, no allocation).
#include "engram/actuator/actuation_controller.hpp"
#include "engram/planner/wire.hpp"
#include "engram/runtime/clock.hpp"
#include "engram/runtime/dds.hpp"

namespace engram::actuator {

static_assert(static_cast<int>(msg::SOURCE_STOP) == static_cast<int>(planner::Source::Stop));
static_assert(msg::HOPS == kHops);

/// A command as the controller takes it (its action validated on arrival).
inline Command from_msg(const msg::ActionCommand& c, const rt::Origin& writer) noexcept {
  Command in;
  in.writer = writer.handle;
  in.seq = c.decision_seq();
  components::from_msg(c.action(), in.action);
  in.source = static_cast<std::uint8_t>(c.source());
  in.frame_seq = c.frame_seq();
  in.frame_stamp_ns = c.frame_stamp_ns();
  in.frame_taken_ns = c.frame_taken_ns();
  in.percept_published_ns = c.percept_published_ns();
  in.percept_taken_ns = c.percept_taken_ns();
  in.decided_ns = c.decided_ns();
  return in;
}

inline void to_msg(const StateOut& o, msg::ActuatorState& s) noexcept {
  s.command_seq(o.command_seq);
  s.action(components::to_msg(o.action));
  s.source(static_cast<msg::CommandSource>(o.source));
  s.done(o.done);
  s.done_stamp_ns(o.stamp_ns);
  s.frame_seq(o.frame_seq);
  s.frame_stamp_ns(o.frame_stamp_ns);
  s.applied_ns(o.applied_ns);
  s.watchdog_stop(o.watchdog_stop);
  s.rejected(o.rejected);
  s.has_odometry(o.has_odometry);
  s.odom_forward_m(o.has_odometry ? o.odometry.forward_m : 0.0f);
  s.odom_turn_rad(o.has_odometry ? o.odometry.turn_rad : 0.0f);
}

/// The body's pose, out on sim/pose.
class PoseOut final : public BodySink {
 public:
  rt::Writer<msg::SimPose> writer;
  void pose(const BodyPose& b) noexcept override {
    if (msg::SimPose* p = writer.begin_publish()) {
      p->x(b.x);
      p->y(b.y);
      p->heading(b.heading);
      p->off_x(b.off_x);
      p->off_y(b.off_y);
      p->off_heading_deg(b.off_heading_deg);
      p->stamp_ns(rt::realtime_ns());
      p->command_seq(b.actions);
      writer.commit_publish();
    }
  }
};

}  // namespace engram::actuator
