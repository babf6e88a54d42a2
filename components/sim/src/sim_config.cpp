#include "engram/sim/sim_config.hpp"

namespace engram::sim {

void add_sim_schema(ConfigSchema& s) {
  s.add_int("render.width", 160, 8, 640, "rendered view width");
  s.add_int("render.height", 120, 6, 480, "rendered view height");
  s.add_double("render.fov_deg", 70.0, 10.0, 170.0, "horizontal field of view");
  s.add_string("sim.profile", "realistic",
               "realistic: the noise, drift, slip and jitter keys apply; ideal: all of them are 0 (exact repeats)",
               {"realistic", "ideal"});
  s.add_double("render.noise", 4.0, 0.0, 100.0, "pixel noise std-dev (grey levels)");
  s.add_double("render.drift", 0.2, 0.0, 0.9, "lighting drift amplitude (fraction of brightness)");
  s.add_double("render.drift_period", 2000.0, 1.0, 1e9, "frames per lighting drift cycle");
  s.add_int("kinematics.headings", 8, 4, 8, "headings: 8 or 4");
  s.add_bool("kinematics.allow_back", false, "enable the back action");
  s.add_double("kinematics.slip", 0.05, 0.0, 1.0, "probability an action slips (nothing or overshoot)");
  s.add_double("kinematics.position_jitter", 0.1, 0.0, 0.4, "std-dev of the rest position off the cell centre (fraction of a cell)");
  s.add_double("kinematics.heading_jitter_deg", 3.0, 0.0, 15.0, "std-dev of the rest heading off the nominal one (degrees)");
  s.add_double("odometry.distance_noise", 0.02, 0.0, 1.0, "wheel odometry: std-dev of a forward's measured distance, as a fraction of it");
  s.add_double("odometry.turn_noise_deg", 1.0, 0.0, 45.0, "wheel odometry: std-dev of a spin's measured turn (degrees)");
}

namespace {
bool ideal(const Config& c) { return c.get_string("sim.profile") == "ideal"; }
}  // namespace

RenderConfig render_config_from(const Config& c) {
  RenderConfig r;
  r.width = static_cast<int>(c.get_int("render.width"));
  r.height = static_cast<int>(c.get_int("render.height"));
  r.fov_deg = c.get_double("render.fov_deg");
  r.noise = ideal(c) ? 0.0 : c.get_double("render.noise");
  r.drift = ideal(c) ? 0.0 : c.get_double("render.drift");
  r.drift_period = c.get_double("render.drift_period");
  return r;
}

KinematicsConfig kinematics_config_from(const Config& c) {
  KinematicsConfig k;
  k.headings = static_cast<int>(c.get_int("kinematics.headings"));
  k.allow_back = c.get_bool("kinematics.allow_back");
  k.slip = ideal(c) ? 0.0 : c.get_double("kinematics.slip");
  k.position_jitter = ideal(c) ? 0.0 : c.get_double("kinematics.position_jitter");
  k.heading_jitter_deg = ideal(c) ? 0.0 : c.get_double("kinematics.heading_jitter_deg");
  k.distance_noise = ideal(c) ? 0.0 : c.get_double("odometry.distance_noise");
  k.turn_noise_deg = ideal(c) ? 0.0 : c.get_double("odometry.turn_noise_deg");
  return k;
}

}  // namespace engram::sim
