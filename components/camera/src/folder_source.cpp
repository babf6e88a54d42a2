// file:FOLDER: the images in a folder (png, jpg, bmp, ppm), in name order,
// one per camera period. An unreadable image is reported and skipped.
#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "capture_util.hpp"
#include "file_sources.hpp"

namespace fs = std::filesystem;

namespace engram::camera {
namespace {

class FolderSource final : public CameraSource {
 public:
  FolderSource(std::string path, const SourceSettings& s) : path_(std::move(path)), s_(s) {}

  Status open() override {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(path_, ec)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".ppm") images_.push_back(e.path().string());
    }
    if (ec) return make_error(fmt::format("camera source folder {}: {}", path_, ec.message()));
    std::sort(images_.begin(), images_.end());
    if (images_.empty()) return make_error(fmt::format("camera source folder {} holds no images (png, jpg, bmp, ppm)", path_));
    status_.set(fmt::format("playing {} images from {}", images_.size(), path_));
    return {};
  }
  bool blocking() const noexcept override { return true; }
  ReadStatus read(Frame& out) noexcept override {
    try {
      detail::pace(due_ns_, std::max<std::int64_t>(s_.period_ns, 1'000'000));
      if (next_ >= images_.size()) {
        if (!s_.loop) {
          status_.set("end of images");
          return ReadStatus::End;
        }
        next_ = 0;
      }
      const std::string& file = images_[next_++];
      bgr_ = cv::imread(file, cv::IMREAD_COLOR);
      if (bgr_.empty()) {
        fmt::print(stderr, "engram-camera: {} is not a readable image; skipped\n", file);
        return ReadStatus::Bad;
      }
      out.stamp_ns = rt::realtime_ns();
      detail::to_rgb(bgr_, s_, sized_, rgb_, out);
      return ReadStatus::Frame;
    } catch (const std::exception& e) {
      status_.set(fmt::format("image error: {}", e.what()));
      return ReadStatus::Bad;
    }
  }
  std::string status() const override { return status_.get(); }

 private:
  std::string path_;
  SourceSettings s_;
  std::vector<std::string> images_;
  std::size_t next_ = 0;
  cv::Mat bgr_, sized_, rgb_;
  std::int64_t due_ns_ = 0;
  detail::StatusText status_{"starting"};
};

}  // namespace

Result<std::unique_ptr<CameraSource>> make_folder_source(const std::string& path, const SourceSettings& s) {
  return std::unique_ptr<CameraSource>(std::make_unique<FolderSource>(path, s));
}

}  // namespace engram::camera
