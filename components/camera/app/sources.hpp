#pragma once
// The camera sources engram-camera can use, by kind (camera.source=KIND:ARG).
#include <span>

#include "engram/camera/camera_source.hpp"

namespace engram::camera {
/// Not real-time safe. The registry: every source's kind, usage and factory.
std::span<const SourceEntry> builtin_sources();
}  // namespace engram::camera
