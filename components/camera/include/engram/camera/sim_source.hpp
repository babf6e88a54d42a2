#pragma once
// The simulated camera as a camera source (sim:WORLD): renders the view
// from the body's newest pose (the PoseFeed; engram-camera feeds it from
// sim/pose) with the configured perception profile (render.*, sim.profile).
// Renders in the control loop: bounded work, no allocation after open.
// Built in library engram_camera_sim, with ENGRAM_SIM_DRIVERS.
#include "engram/camera/camera_source.hpp"
#include "engram/runtime/config.hpp"

namespace engram::camera {

/// Not real-time safe. Reads the world file ARG, kinematics.headings and the render keys.
Result<std::unique_ptr<CameraSource>> make_sim_source(const SourceContext& ctx);
/// Not real-time safe. The keys the sim source reads (render.*, kinematics.*, sim.profile).
void add_sim_source_keys(ConfigSchema& s);

}  // namespace engram::camera
