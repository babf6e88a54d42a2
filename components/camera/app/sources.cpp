// The registry of camera sources. A new source is one file with its
// factory, and one line here.
#include "sources.hpp"

#if ENGRAM_SIM_DRIVERS
#include "engram/camera/sim_source.hpp"
#endif

namespace engram::camera {

std::span<const SourceEntry> builtin_sources() {
  static const SourceEntry kSources[] = {
      {"v4l2", "v4l2:/dev/videoN", &make_v4l2_source},
      {"file", "file:PATH (a video or a folder of images)", &make_file_source},
#if ENGRAM_SIM_DRIVERS
      {"sim", "sim:WORLD", &make_sim_source, true, &add_sim_source_keys},
#endif
      {"pattern", "pattern", &make_pattern_source},
  };
  return kSources;
}

}  // namespace engram::camera
