// file:PATH: a video (video_file_source.cpp) or a folder of images
// (folder_source.cpp), by what PATH is.
#include <fmt/core.h>

#include <filesystem>

#include "file_sources.hpp"

namespace fs = std::filesystem;

namespace engram::camera {

Result<std::unique_ptr<CameraSource>> make_file_source(const SourceContext& ctx) {
  if (ctx.arg.empty()) return make_error("camera.source file: needs a path (file:PATH)", 2);
  std::error_code ec;
  if (!fs::exists(ctx.arg, ec)) return make_error(fmt::format("camera source file {} does not exist", ctx.arg));
  if (fs::is_directory(ctx.arg, ec)) return make_folder_source(ctx.arg, ctx.settings);
  return make_video_file_source(ctx.arg, ctx.settings);
}

}  // namespace engram::camera
