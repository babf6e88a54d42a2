// The registry of camera sources. A new source is one file with its
// factory, and one line here.
#include "sources.hpp"

#include <array>

#include "engram/sim/sim_camera.hpp"

namespace engram::camera {

std::span<const SourceEntry> builtin_sources() {
  static const std::array<SourceEntry, 4> kSources{{
      {"v4l2", "v4l2:/dev/videoN", &make_v4l2_source},
      {"file", "file:PATH (a video or a folder of images)", &make_file_source},
      {"sim", "sim:WORLD", &sim::make_sim_camera, true},
      {"pattern", "pattern", &make_pattern_source},
  }};
  return kSources;
}

}  // namespace engram::camera
