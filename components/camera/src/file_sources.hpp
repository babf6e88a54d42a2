#pragma once
#include "engram/camera/camera_source.hpp"

namespace engram::camera {
Result<std::unique_ptr<CameraSource>> make_video_file_source(const std::string& path, const SourceSettings& s);
Result<std::unique_ptr<CameraSource>> make_folder_source(const std::string& path, const SourceSettings& s);
}  // namespace engram::camera
