#include <fmt/core.h>

#include "engram/camera/camera_source.hpp"

namespace engram::camera {

Result<std::unique_ptr<CameraSource>> make_source(std::span<const SourceEntry> sources, const std::string& spec,
                                                  const Config& cfg, const SourceSettings& settings, PoseFeed* poses) {
  const auto colon = spec.find(':');
  const std::string kind = spec.substr(0, colon), arg = colon == std::string::npos ? "" : spec.substr(colon + 1);
  std::string usages;
  for (const SourceEntry& s : sources) {
    if (kind == s.kind) {
      auto made = s.make(SourceContext{cfg, arg, settings, poses});
      if (!made) return made.error();
      if (auto st = (*made)->open(); !st) return st.error();
      return made;
    }
    usages += fmt::format("{}{}", usages.empty() ? "" : ", ", s.usage);
  }
  return make_error(fmt::format("camera.source '{}': expected {}", spec, usages), 2);
}

bool source_needs_pose(std::span<const SourceEntry> sources, const std::string& spec) {
  const std::string kind = spec.substr(0, spec.find(':'));
  for (const SourceEntry& s : sources)
    if (kind == s.kind) return s.needs_pose;
  return false;
}

void add_source_keys(ConfigSchema& schema, std::span<const SourceEntry> sources, const std::string& def) {
  std::string usage;
  for (const SourceEntry& s : sources) usage += fmt::format("{}{}", usage.empty() ? "" : " | ", s.usage);
  schema.add_string("camera.source", def, usage);
  for (const SourceEntry& s : sources)
    if (s.add_keys) schema.add_keys_for("camera.source", s.kind, s.add_keys);
}

}  // namespace engram::camera
