#include "engram/camera/sim_source.hpp"

#include <fmt/core.h>

#include <cmath>
#include <filesystem>

#include "engram/runtime/clock.hpp"
#include "engram/sim/sim_config.hpp"
#include "engram/sim/renderer.hpp"
#include "engram/sim/world.hpp"

namespace engram::sim {
namespace {

class SimCamera final : public camera::CameraSource {
 public:
  SimCamera(World world, int headings, const RenderConfig& rc, camera::PoseFeed* poses, std::string name)
      : world_(std::move(world)), renderer_(world_, headings, rc), poses_(poses), name_(std::move(name)) {
    pose_.x = world_.start.x;
    pose_.y = world_.start.y;
    pose_.heading = world_.start.heading;
  }
  Status open() override { return {}; }
  bool blocking() const noexcept override { return false; }
  camera::ReadStatus read(camera::Frame& out) noexcept override {
    if (poses_) (void)poses_->latest(pose_);
    const Pose p{pose_.x, pose_.y, pose_.heading, pose_.off_x, pose_.off_y, pose_.off_heading_deg};
    // A pose from the network is checked before it is drawn.
    if (!world_.free(p.x, p.y) || !(std::abs(p.off_x) < 0.5f) || !(std::abs(p.off_y) < 0.5f) ||
        !(std::abs(p.off_heading_deg) < 90.0f))
      return camera::ReadStatus::Bad;
    out.stamp_ns = rt::realtime_ns();
    out.rgb = renderer_.render(p, frames_++);  // the renderer's buffer: a header, no copy
    out.has_pose = true;
    out.pose = pose_;
    return camera::ReadStatus::Frame;
  }
  std::string status() const override { return "rendering " + name_; }

 private:
  World world_;
  Renderer renderer_;
  camera::PoseFeed* poses_;
  std::string name_;
  camera::CameraPose pose_;
  std::uint64_t frames_ = 0;
};

}  // namespace

}  // namespace engram::sim

namespace engram::camera {

void add_sim_source_keys(ConfigSchema& s) { sim::add_sim_schema(s); }

Result<std::unique_ptr<CameraSource>> make_sim_source(const SourceContext& ctx) {
  using namespace sim;
  auto w = load_world(ctx.arg);
  if (!w) return w.error();
  RenderConfig rc = render_config_from(ctx.cfg);
  rc.width = ctx.settings.width;
  rc.height = ctx.settings.height;
  const int headings = static_cast<int>(ctx.cfg.get_int("kinematics.headings"));
  return std::unique_ptr<CameraSource>(std::make_unique<SimCamera>(
      std::move(w).value(), headings, rc, ctx.poses, std::filesystem::path(ctx.arg).filename().string()));
}

}  // namespace engram::camera
