#include "engram/actuator/sim_driver.hpp"

#include "engram/runtime/paths.hpp"
#include "engram/sim/sim_config.hpp"
#include "engram/sim/kinematics.hpp"
#include "engram/sim/world.hpp"

namespace engram::sim {
namespace {

class SimActuator final : public actuator::ActuatorDriver {
 public:
  SimActuator(World world, const KinematicsConfig& kc, std::int64_t action_ns, actuator::BodySink& body)
      : world_(std::move(world)), kin_(world_, kc), pose_(world_.start), action_(action_ns), body_(body) {}

  Status open() override {
    report();  // where the body starts, before any action
    return {};
  }
  bool write(planner::Action a, std::int64_t now_ns) noexcept override {
    action_.start(a, now_ns);
    if (a == planner::Action::Stop) return true;  // a grid body is at rest between actions
    const Pose from = pose_;
    const StepResult r = kin_.step(pose_, a);
    pose_ = r.pose;
    const map::Odometry m = kin_.odometry(from, a, r);  // what the wheels measured
    measured_ = actuator::MeasuredMotion{m.forward_m, m.turn_rad};
    ++actions_;
    report();
    return true;
  }
  actuator::DriveState read(std::int64_t now_ns) noexcept override {
    if (++reads_ % 10 == 0) report();  // also let late joiners see where the body is
    return action_.state(now_ns);
  }
  void stop() noexcept override { action_.stop(); }
  bool odometry(actuator::MeasuredMotion& out) const noexcept override {
    out = measured_;
    return true;
  }

 private:
  void report() noexcept {
    actuator::BodyPose p;
    p.x = pose_.x;
    p.y = pose_.y;
    p.heading = pose_.heading;
    p.off_x = pose_.off_x;
    p.off_y = pose_.off_y;
    p.off_heading_deg = pose_.off_heading_deg;
    p.actions = actions_;
    body_.pose(p);
  }
  World world_;
  Kinematics kin_;
  Pose pose_;
  actuator::TimedAction action_;
  actuator::BodySink& body_;
  std::uint64_t actions_ = 0, reads_ = 0;
  actuator::MeasuredMotion measured_{};
};

}  // namespace

}  // namespace engram::sim

namespace engram::actuator {

void add_sim_driver_keys(ConfigSchema& s) {
  s.add_string("actuator.world", rt::data_file("config/worlds/default.yaml"), "sim driver: world file");
  s.add_int("actuator.seed", 1, 0, 2'000'000'000, "sim driver: seed of the slip");
  sim::add_sim_schema(s);
}

Result<std::unique_ptr<ActuatorDriver>> make_sim_driver(const DriverContext& ctx) {
  using namespace sim;
  auto w = load_world(ctx.cfg.get_string("actuator.world"));
  if (!w) return w.error();
  auto kc = kinematics_config_from(ctx.cfg);
  kc.seed = static_cast<std::uint64_t>(ctx.cfg.get_int("actuator.seed"));
  kc.cell_m = w.value().cell_size;
  const auto action_ns = static_cast<std::int64_t>(ctx.cfg.get_double("actuator.action_s") * 1e9);
  return std::unique_ptr<ActuatorDriver>(std::make_unique<SimActuator>(std::move(w).value(), kc, action_ns, ctx.body));
}

}  // namespace engram::actuator
