// Camera sources in process: folder (every image, name order, looping, a
// bad file skipped), video file (paced at its frame rate), pattern, the sim
// camera from a pose feed, the registry's errors, and no allocation per
// frame for the sources read in the control loop.
#include "engram/camera/camera_source.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "alloc_counter.hpp"
#include "engram/runtime/clock.hpp"
#include "engram/sim/sim_config.hpp"
#include "sources.hpp"

using namespace engram;
using namespace engram::camera;
namespace fs = std::filesystem;

namespace {

// As engram-camera does: OpenCV's loops stay on the calling thread (its
// pool is not built with the sanitizers the TSan build runs these under).
const bool kOneThread = [] {
  cv::setNumThreads(0);
  return true;
}();

Config camera_config(const std::vector<std::string>& sets = {}) {
  ConfigSchema schema;
  sim::add_sim_schema(schema);
  auto c = load_config_text(schema, "", "test", sets);
  EXPECT_TRUE(c.ok()) << (c.ok() ? "" : c.error().message);
  return std::move(c).value();
}

SourceSettings small(bool loop = true) {
  SourceSettings s;
  s.width = 32;
  s.height = 24;
  s.loop = loop;
  s.retry_s = 0;
  s.period_ns = 2'000'000;
  return s;
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("engram_camera_" + std::to_string(getpid()) + "_" +
                                               ::testing::UnitTest::GetInstance()->current_test_info()->name());
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

cv::Mat solid(cv::Vec3b bgr) { return cv::Mat(48, 64, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2])); }

class FixedPose final : public PoseFeed {
 public:
  bool latest(CameraPose& out) noexcept override {
    out = pose;
    return true;
  }
  CameraPose pose;
};

}  // namespace

TEST(CameraSources, AFolderPlaysEveryImageInNameOrderSkipsABadOneAndLoops) {
  TempDir d;
  ASSERT_TRUE(cv::imwrite((d.path / "b.png").string(), solid({0, 0, 255})));  // red, second by name
  ASSERT_TRUE(cv::imwrite((d.path / "a.png").string(), solid({255, 0, 0})));  // blue, first
  std::ofstream(d.path / "c.jpg") << "not an image";
  std::ofstream(d.path / "notes.txt") << "ignored";
  const Config cfg = camera_config();
  auto src = make_source(builtin_sources(), "file:" + d.path.string(), cfg, small(), nullptr);
  ASSERT_TRUE(src.ok()) << src.error().message;
  EXPECT_TRUE((*src)->blocking());
  Frame f;
  std::vector<std::string> seen;
  for (int k = 0; k < 6; ++k) {
    const ReadStatus st = (*src)->read(f);
    if (st == ReadStatus::Bad) {
      seen.push_back("bad");
      continue;
    }
    ASSERT_EQ(st, ReadStatus::Frame);
    ASSERT_EQ(f.rgb.cols, 32);
    ASSERT_EQ(f.rgb.rows, 24);
    const cv::Vec3b px = f.rgb.at<cv::Vec3b>(5, 5);  // RGB
    seen.push_back(px[2] == 255 ? "blue" : px[0] == 255 ? "red" : "?");
  }
  EXPECT_EQ(seen, (std::vector<std::string>{"blue", "red", "bad", "blue", "red", "bad"}));
}

TEST(CameraSources, AFolderThatDoesNotLoopEnds) {
  TempDir d;
  ASSERT_TRUE(cv::imwrite((d.path / "a.png").string(), solid({1, 2, 3})));
  auto src = make_source(builtin_sources(), "file:" + d.path.string(), camera_config(), small(false), nullptr);
  ASSERT_TRUE(src.ok()) << src.error().message;
  Frame f;
  EXPECT_EQ((*src)->read(f), ReadStatus::Frame);
  EXPECT_EQ((*src)->read(f), ReadStatus::End);
  EXPECT_EQ((*src)->status(), "end of images");
}

TEST(CameraSources, AVideoIsPlayedAtItsFrameRate) {
  TempDir d;
  const std::string file = (d.path / "clip.avi").string();
  {
    cv::VideoWriter w(file, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 20.0, cv::Size(64, 48));
    ASSERT_TRUE(w.isOpened());
    for (int k = 0; k < 10; ++k) w.write(solid({static_cast<std::uint8_t>(k * 20), 0, 0}));
  }
  auto src = make_source(builtin_sources(), "file:" + file, camera_config(), small(), nullptr);
  ASSERT_TRUE(src.ok()) << src.error().message;
  EXPECT_NE((*src)->status().find("20.0 frames/s"), std::string::npos) << (*src)->status();
  Frame f;
  const auto t0 = std::chrono::steady_clock::now();
  int frames = 0;
  while (frames < 6) {
    const ReadStatus st = (*src)->read(f);
    ASSERT_NE(st, ReadStatus::End);
    frames += st == ReadStatus::Frame;
  }
  // Six frames at 20 frames/s take at least five intervals of 50 ms (a
  // lower bound only: a busy machine makes it slower, never faster).
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(s, 0.24) << "the video was not paced";
  EXPECT_EQ(f.rgb.cols, 32);
}

TEST(CameraSources, BadSourcesAreRefusedWithTheReason) {
  const Config cfg = camera_config();
  auto unknown = make_source(builtin_sources(), "webcam", cfg, small(), nullptr);
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().code, 2);
  EXPECT_NE(unknown.error().message.find("camera.source 'webcam': expected v4l2:/dev/videoN"), std::string::npos)
      << unknown.error().message;
  auto missing = make_source(builtin_sources(), "file:/nonexistent/clip.mp4", cfg, small(), nullptr);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("/nonexistent/clip.mp4 does not exist"), std::string::npos);
  TempDir d;
  auto empty = make_source(builtin_sources(), "file:" + d.path.string(), cfg, small(), nullptr);
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.error().message.find("holds no images"), std::string::npos);
  std::ofstream(d.path / "clip.mp4") << "not a video";
  auto broken = make_source(builtin_sources(), "file:" + (d.path / "clip.mp4").string(), cfg, small(), nullptr);
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.error().message.find("is not a readable video"), std::string::npos);
  auto device = make_source(builtin_sources(), "v4l2:/dev/video99", cfg, small(), nullptr);
  ASSERT_FALSE(device.ok());
  EXPECT_NE(device.error().message.find("/dev/video99 does not exist"), std::string::npos) << device.error().message;
  auto world = make_source(builtin_sources(), "sim:/nonexistent/world.yaml", cfg, small(), nullptr);
  ASSERT_FALSE(world.ok());
  EXPECT_NE(world.error().message.find("/nonexistent/world.yaml"), std::string::npos) << world.error().message;
}

TEST(CameraSources, TheSimCameraRendersFromThePoseFeedAndRefusesImpossiblePoses) {
  const std::string world = std::string(ENGRAM_SOURCE_DIR) + "/tests/integration/worlds/closed.yaml";
  EXPECT_TRUE(source_needs_pose(builtin_sources(), "sim:" + world));
  EXPECT_FALSE(source_needs_pose(builtin_sources(), "pattern"));
  FixedPose feed;
  feed.pose.x = 1;
  feed.pose.y = 1;
  auto src = make_source(builtin_sources(), "sim:" + world, camera_config({"sim.profile=ideal"}), small(), &feed);
  ASSERT_TRUE(src.ok()) << src.error().message;
  EXPECT_FALSE((*src)->blocking());
  Frame a, b;
  ASSERT_EQ((*src)->read(a), ReadStatus::Frame);
  EXPECT_TRUE(a.has_pose);
  EXPECT_EQ(a.pose.x, 1);
  const cv::Mat first = a.rgb.clone();
  feed.pose.heading = 2;  // turned round: another view
  ASSERT_EQ((*src)->read(b), ReadStatus::Frame);
  EXPECT_GT(cv::norm(first, b.rgb, cv::NORM_L1), 0.0);
  feed.pose.off_x = 0.7f;  // off the cell: impossible
  EXPECT_EQ((*src)->read(b), ReadStatus::Bad);
  feed.pose.off_x = 0;
  feed.pose.x = -5;  // outside the world
  EXPECT_EQ((*src)->read(b), ReadStatus::Bad);
}

TEST(CameraSources, SourcesReadInTheLoopAllocateNothingPerFrame) {
  const std::string world = std::string(ENGRAM_SOURCE_DIR) + "/tests/integration/worlds/closed.yaml";
  FixedPose feed;
  feed.pose.x = 1;
  feed.pose.y = 1;
  auto sim = make_source(builtin_sources(), "sim:" + world, camera_config(), small(), &feed);  // realistic profile
  auto pattern = make_source(builtin_sources(), "pattern", camera_config(), small(), nullptr);
  ASSERT_TRUE(sim.ok() && pattern.ok());
  Frame f;
  ASSERT_EQ((*sim)->read(f), ReadStatus::Frame);  // warm up
  ASSERT_EQ((*pattern)->read(f), ReadStatus::Frame);
  const long before = test::allocations();
  for (int k = 0; k < 200; ++k) {
    feed.pose.heading = k % 4;
    ASSERT_EQ((*sim)->read(f), ReadStatus::Frame);
    ASSERT_EQ((*pattern)->read(f), ReadStatus::Frame);
  }
  EXPECT_EQ(test::allocations() - before, 0) << "allocations in 200 sim and pattern frames";
}
