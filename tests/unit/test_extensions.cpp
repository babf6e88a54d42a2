// Every extension point has one shape: a new kind is one file (here, one
// class and its factory each) and one registry line (here, the test's own
// registry: the built-in entries and the dummy). docs/extending.md walks
// through the same four.
#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

#include "drivers.hpp"
#include "engram/actuator/actuator_driver.hpp"
#include "engram/camera/camera_source.hpp"
#include "engram/clustering/clusterer_registry.hpp"
#include "engram/clustering/feature_kinds.hpp"
#include "engram/clustering/features.hpp"
#include "engram/clustering/memory.hpp"
#include "engram/planner/wire.hpp"
#include "engram/planner/help_reason.hpp"
#include "sources.hpp"

using namespace engram;

namespace {

// ---- a clusterer: the first `memory.first_come_nodes` views, then nothing new ----
constexpr auto kFirstCome = static_cast<clustering::ClustererKind>(200);

class FirstCome final : public clustering::Clusterer {
 public:
  FirstCome(int dims, std::uint32_t nodes) : Clusterer(kFirstCome, dims, nodes) {}
  clustering::Match learn(const float* x) noexcept override {
    ++steps_;
    if (node_count_ < capacity_) {
      protos_.row(node_count_) = Eigen::Map<const Eigen::RowVectorXf>(x, dims_);
      counts_[node_count_] = 1;
      ++version_;
      return {node_count_++, 0.0f};
    }
    return classify(x);
  }

 protected:
  void save_params(persist::BlobWriter&) const override {}
  Status load_params(persist::BlobReader&) override { return {}; }
};

Result<std::unique_ptr<clustering::Clusterer>> make_first_come(const clustering::ClustererConfig& cfg, int dims) {
  const auto nodes = static_cast<std::uint32_t>(std::stoul(cfg.params.at("memory.first_come_nodes")));
  if (nodes > cfg.nodes) return make_error("memory.first_come_nodes must not exceed memory.nodes", 2);
  return std::unique_ptr<clustering::Clusterer>(std::make_unique<FirstCome>(dims, nodes));
}
void first_come_keys(ConfigSchema& s) { s.add_int("memory.first_come_nodes", 2, 1, 4096, "first_come: nodes kept"); }

std::vector<clustering::ClustererEntry> clusterers() {
  auto r = std::vector<clustering::ClustererEntry>(clustering::builtin_clusterers().begin(),
                                                   clustering::builtin_clusterers().end());
  r.push_back({"first_come", kFirstCome, "the first views, kept", &make_first_come, &first_come_keys});  // the one line
  return r;
}

// ---- a camera source: a constant grey (camera.source=grey:LEVEL) ----
class GreySource final : public camera::CameraSource {
 public:
  GreySource(int level, const camera::SourceSettings& s) : level_(level), s_(s) {}
  Status open() override { return {}; }
  bool blocking() const noexcept override { return false; }
  camera::ReadStatus read(camera::Frame& out) noexcept override {
    if (out.rgb.rows != s_.height || out.rgb.cols != s_.width) return camera::ReadStatus::Bad;  // given a buffer by the test
    out.rgb.setTo(cv::Scalar::all(level_));
    return camera::ReadStatus::Frame;
  }
  std::string status() const override { return "grey"; }

 private:
  int level_;
  camera::SourceSettings s_;
};
Result<std::unique_ptr<camera::CameraSource>> make_grey(const camera::SourceContext& ctx) {
  const int level = ctx.arg.empty() ? static_cast<int>(ctx.cfg.get_int("grey.level")) : std::stoi(ctx.arg);
  return std::unique_ptr<camera::CameraSource>(std::make_unique<GreySource>(level, ctx.settings));
}
void grey_keys(ConfigSchema& s) { s.add_int("grey.level", 128, 0, 255, "grey source: the level when none is given"); }

std::vector<camera::SourceEntry> sources() {
  auto r = std::vector<camera::SourceEntry>(camera::builtin_sources().begin(), camera::builtin_sources().end());
  r.push_back({"grey", "grey[:LEVEL]", &make_grey, false, &grey_keys});  // the one line
  return r;
}

// ---- an actuator driver: counts the actions it is given ----
class CountingDriver final : public actuator::ActuatorDriver {
 public:
  bool write(planner::Action, std::int64_t now_ns) noexcept override {
    ++writes;
    t_.start(planner::Action::Forward, now_ns);
    return true;
  }
  actuator::DriveState read(std::int64_t now_ns) noexcept override { return t_.state(now_ns); }
  void stop() noexcept override { t_.stop(); }
  int writes = 0;

 private:
  actuator::TimedAction t_{0};
};
Result<std::unique_ptr<actuator::ActuatorDriver>> make_counting(const actuator::DriverContext&) {
  return std::unique_ptr<actuator::ActuatorDriver>(std::make_unique<CountingDriver>());
}

std::vector<actuator::DriverEntry> drivers() {
  auto r = std::vector<actuator::DriverEntry>(actuator::builtin_drivers().begin(), actuator::builtin_drivers().end());
  r.push_back({"counting", "counts actions", &make_counting});  // the one line
  return r;
}

// ---- a feature kind: the mean brightness of each of width x height blocks ----
constexpr auto kMeans = static_cast<clustering::FeatureKind>(100);

class BlockMeans final : public clustering::FeatureEncoder {
 public:
  explicit BlockMeans(const clustering::FeatureConfig& c) : c_(c) {}
  Status encode(const cv::Mat& image, float* out) override {
    for (int by = 0; by < c_.height; ++by)
      for (int bx = 0; bx < c_.width; ++bx) {
        const cv::Rect r(bx * image.cols / c_.width, by * image.rows / c_.height, image.cols / c_.width, image.rows / c_.height);
        const cv::Scalar m = cv::mean(image(r));
        out[by * c_.width + bx] = static_cast<float>((m[0] + m[1] + m[2]) / (3 * 255.0));
      }
    return {};
  }
  std::string tag() const override { return "means " + std::to_string(c_.width) + "x" + std::to_string(c_.height); }

 private:
  clustering::FeatureConfig c_;
};
int means_channels(const clustering::FeatureConfig&) { return 1; }
void means_size(clustering::FeatureConfig& c) {
  if (c.width == 0) c.width = 2;
  if (c.height == 0) c.height = 2;
}
std::unique_ptr<clustering::FeatureEncoder> make_means(const clustering::FeatureConfig& c) { return std::make_unique<BlockMeans>(c); }

std::vector<clustering::FeatureKindEntry> feature_kinds() {
  auto r = std::vector<clustering::FeatureKindEntry>(clustering::builtin_feature_kinds().begin(),
                                                     clustering::builtin_feature_kinds().end());
  r.push_back({"means", kMeans, "block means", &means_channels, &means_size, &make_means});  // the one line
  return r;
}

struct NoBody final : actuator::BodySink {
  void pose(const actuator::BodyPose&) noexcept override {}
};

}  // namespace

TEST(Extending, AClustererIsOneClassAndOneRegistryLine) {
  const auto reg = clusterers();
  ConfigSchema schema;
  clustering::add_memory_schema(schema, reg);
  ASSERT_NE(schema.find("memory.first_come_nodes"), nullptr);
  auto cfg = load_config_text(schema, "memory:\n  clusterer: first_come\n  first_come_nodes: 3\n  nodes: 8\n", "c.yaml", {});
  ASSERT_TRUE(cfg) << cfg.error().message;
  const auto cc = clustering::clusterer_config_from(cfg.value(), reg);
  EXPECT_EQ(cc.kind, kFirstCome);
  auto made = clustering::make_clusterer(cc, 2, "test", reg);
  ASSERT_TRUE(made) << made.error().message;
  auto& c = *made.value();
  const float a[2] = {0, 0}, b[2] = {1, 0}, d[2] = {0, 1}, near_b[2] = {0.9f, 0};
  for (const float* x : {a, b, d}) c.learn(x);
  EXPECT_EQ(c.node_count(), 3u);
  EXPECT_EQ(c.learn(near_b).node, 1u);  // full: the nearest of the first three
  EXPECT_EQ(c.node_count(), 3u);

  // Its memory files record its id: a built-in clusterer refuses them.
  const auto dir = std::filesystem::temp_directory_path() / ("engram_ext_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(clustering::save_clusterer((dir / "m.mem").string(), c));
  clustering::ClustererConfig bc;
  bc.kind = clustering::ClustererKind::Bsoc;
  bc.nodes = 3;
  auto bsoc = clustering::make_clusterer(bc, 2, "test");
  ASSERT_TRUE(bsoc);
  const auto st = clustering::load_clusterer((dir / "m.mem").string(), *bsoc.value());
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("unknown (id 200)"), std::string::npos) << st.error().message;
  std::filesystem::remove_all(dir);

  // The built-in registry does not know it.
  auto unknown = load_config_text(schema, "", "c.yaml", {"memory.clusterer=first_come"});
  ASSERT_TRUE(unknown);
  ConfigSchema builtin_only;
  clustering::add_memory_schema(builtin_only);
  EXPECT_FALSE(load_config_text(builtin_only, "", "c.yaml", {"memory.clusterer=first_come"}));
}

TEST(Extending, AFeatureKindIsOneEncoderAndOneRegistryLine) {
  const auto reg = feature_kinds();
  clustering::FeatureConfig fc;
  fc.kind = kMeans;
  fc.width = 0;
  fc.height = 0;
  clustering::find_feature_kind(reg, "means")->default_size(fc);
  clustering::FeatureExtractor fx(fc, reg);
  ASSERT_EQ(fx.dims(), 4);
  EXPECT_EQ(fx.tag(), "means 2x2");
  cv::Mat img(24, 32, CV_8UC3, cv::Scalar::all(0));
  img(cv::Rect(16, 0, 16, 12)).setTo(cv::Scalar::all(255));  // the top right block is white
  float out[4] = {};
  ASSERT_TRUE(fx.extract(img, out));
  EXPECT_FLOAT_EQ(out[0], 0.0f);
  EXPECT_FLOAT_EQ(out[1], 1.0f);
  EXPECT_FLOAT_EQ(out[3], 0.0f);
  // The built-in registry does not know it: the extractor says so instead of guessing.
  clustering::FeatureExtractor unknown(fc);
  EXPECT_FALSE(unknown.extract(img, out));
}

TEST(Extending, ACameraSourceIsOneClassAndOneRegistryLineAndItsKeysComeWithIt) {
  const auto reg = sources();
  ConfigSchema schema;
  camera::add_source_keys(schema, reg, "grey");
  auto cfg = load_config_text(schema, "", "c.yaml", {"grey.level=40"});
  ASSERT_TRUE(cfg) << cfg.error().message;
  camera::SourceSettings s;
  s.width = 4;
  s.height = 3;
  auto src = camera::make_source(reg, cfg.value().get_string("camera.source"), cfg.value(), s, nullptr);
  ASSERT_TRUE(src) << src.error().message;
  camera::Frame f;
  f.rgb.create(3, 4, CV_8UC3);
  ASSERT_EQ(src.value()->read(f), camera::ReadStatus::Frame);
  EXPECT_EQ(f.rgb.at<cv::Vec3b>(2, 3)[1], 40);
  // Its key applies only when it is the source.
  auto other = load_config_text(schema, "", "c.yaml", {"camera.source=pattern", "grey.level=40"});
  ASSERT_FALSE(other);
  EXPECT_NE(other.error().message.find("applies only with camera.source=grey"), std::string::npos) << other.error().message;
}

TEST(Extending, AnActuatorDriverIsOneClassAndOneRegistryLine) {
  const auto reg = drivers();
  ConfigSchema schema;
  actuator::add_driver_keys(schema, reg, "counting");
  auto cfg = load_config_text(schema, "", "c.yaml", {});
  ASSERT_TRUE(cfg) << cfg.error().message;
  NoBody body;
  auto d = actuator::make_driver(reg, cfg.value().get_string("actuator.driver"), actuator::DriverContext{cfg.value(), body});
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_TRUE(d.value()->write(planner::Action::Forward, 0));
  EXPECT_EQ(d.value()->read(1), actuator::DriveState::Done);
  EXPECT_EQ(static_cast<CountingDriver&>(*d.value()).writes, 1);
}

// A help reason is a line of ENGRAM_HELP_REASONS and an IDL enumerator
// (a compile-time table: it cannot be added by a test at run time). Every
// line of the table is a reason with a wire value and a name.
TEST(Extending, EveryHelpReasonOfTheTableHasAWireValueAndAName) {
  std::vector<std::string> names;
#define ENGRAM_NAME(name, wire, idl) names.push_back(planner::to_string(planner::HelpReason::name));
  ENGRAM_HELP_REASONS(ENGRAM_NAME)
#undef ENGRAM_NAME
  EXPECT_EQ(names, (std::vector<std::string>{"no_path", "over_estimate", "perception_lost", "ambiguous", "ambiguous_goal"}));
}
