#pragma once
// The simulated camera as a camera source (sim:WORLD): renders the view
// from the body's newest pose (the PoseFeed; engram-camera feeds it from
// sim/pose) with the configured perception profile (render.*, sim.profile).
// Renders in the control loop: bounded work, no allocation after open.
#include "engram/camera/camera_source.hpp"

namespace engram::sim {

/// Not real-time safe. Reads the world file ARG, kinematics.headings and the render keys.
Result<std::unique_ptr<camera::CameraSource>> make_sim_camera(const camera::SourceContext& ctx);

}  // namespace engram::sim
