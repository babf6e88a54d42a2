#pragma once
// CameraSource: where frames come from, kept apart from the component that
// publishes them. A source opens, reads frames (RGB, the configured size)
// and closes. Sources that block (a device, a file) are read on a capture
// thread by the camera component; the others (the simulator, a test
// pattern) render within the control loop, in bounded time.
//
// Sources are chosen by `camera.source` = KIND[:ARG] from a registry: a
// source is one file with a factory, plus one line in the registry's list
// (components/camera/app/sources.cpp).
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <span>
#include <string>

#include "engram/runtime/config.hpp"
#include "engram/runtime/result.hpp"

namespace engram::camera {

/// Where the camera was when it took the frame, for sources that know it
/// (the simulator): a grid cell and heading step, and the continuous offset.
struct CameraPose {
  std::int32_t x = 0, y = 0, heading = 0;
  float off_x = 0, off_y = 0, off_heading_deg = 0;
  std::uint64_t actions = 0;  // body actions the pose reflects
};

/// The newest pose of the body the camera rides on (engram-camera feeds it
/// from sim/pose). Real-time safe: called from the control loop.
class PoseFeed {
 public:
  virtual ~PoseFeed() = default;
  /// The newest pose; false while none has arrived.
  virtual bool latest(CameraPose& out) noexcept = 0;
};

struct Frame {
  cv::Mat rgb;  // CV_8UC3, height x width; the source may reuse its buffer
  std::int64_t stamp_ns = 0;  // wall clock at capture
  bool has_pose = false;
  CameraPose pose;
};

enum class ReadStatus : std::uint8_t {
  Frame,    // `out` holds a new frame
  NoFrame,  // nothing new yet (the source paces itself), try again later
  End,      // a file or folder came to its end and does not loop
  Bad,      // this frame could not be made (an impossible pose); counted
  Lost,     // the device went away; the source is reopening it
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  /// Not real-time safe. Opens the device or files; a status saying why not.
  virtual Status open() = 0;
  /// Whether read() blocks (a device, a file paced at its frame rate).
  virtual bool blocking() const noexcept = 0;
  /// Blocking sources: not real-time safe, called on a capture thread.
  /// The others: real-time safe.
  virtual ReadStatus read(Frame& out) noexcept = 0;
  /// Not real-time safe. What the source is doing, for the health report.
  virtual std::string status() const = 0;
  /// Not real-time safe.
  virtual void close() noexcept {}
};

struct SourceSettings {
  int width = 160, height = 120;
  bool loop = true;             // files and folders start again at the end
  double retry_s = 10;          // a missing device is retried this long at start
  std::int64_t period_ns = 0;   // the camera loop's period (pacing of folders)
};

/// What a factory gets.
struct SourceContext {
  const Config& cfg;
  std::string arg;  // after "KIND:" in camera.source
  SourceSettings settings;
  PoseFeed* poses = nullptr;  // for sources that render from the body's pose
};

using SourceFactory = Result<std::unique_ptr<CameraSource>> (*)(const SourceContext&);

struct SourceEntry {
  const char* kind;
  const char* usage;  // e.g. "v4l2:/dev/videoN"
  SourceFactory make;
  bool needs_pose = false;  // renders from the body's pose (give it a PoseFeed)
  void (*add_keys)(ConfigSchema&) = nullptr;  // the keys only this source reads (offered when it is chosen)
};

/// Not real-time safe. Declares camera.source (default `def`, the usage of
/// each source as its help) and each source's own keys, for that source.
void add_source_keys(ConfigSchema& schema, std::span<const SourceEntry> sources, const std::string& def);

/// Not real-time safe. Whether the source camera.source names wants a PoseFeed.
bool source_needs_pose(std::span<const SourceEntry> sources, const std::string& spec);

/// Not real-time safe. The source camera.source names (KIND[:ARG]), made
/// and opened; exit code 2 naming the choices when KIND is unknown.
Result<std::unique_ptr<CameraSource>> make_source(std::span<const SourceEntry> sources, const std::string& spec,
                                                  const Config& cfg, const SourceSettings& settings, PoseFeed* poses);

// The built-in sources of this library (factories: not real-time safe).
Result<std::unique_ptr<CameraSource>> make_v4l2_source(const SourceContext& ctx);     // v4l2:/dev/videoN
Result<std::unique_ptr<CameraSource>> make_file_source(const SourceContext& ctx);     // file:VIDEO or file:FOLDER
Result<std::unique_ptr<CameraSource>> make_pattern_source(const SourceContext& ctx);  // pattern

}  // namespace engram::camera
