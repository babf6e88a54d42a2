#include "engram/runtime/config.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace engram;

namespace {
ConfigSchema schema() {
  ConfigSchema s;
  s.add_int("loop.period_ms", 100, 1, 10000, "period");
  s.add_double("som.alpha", 0.9, 0.0, 1.0, "rate");
  s.add_bool("learn", true, "learn");
  s.add_string("clusterer", "touzet", "kind", {"touzet", "kohonen", "bsoc"});
  s.add_int_list("rt.cpus", "", 0, 63, "cpus");
  return s;
}

}  // namespace

TEST(Config, DefaultsFileAndOverrides) {
  auto c = load_config_text(schema(), "loop:\n  period_ms: 50\nclusterer: bsoc\nrt:\n  cpus: [0, 1]\n", "a.yaml",
                            {"som.alpha=0.5"});
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->get_int("loop.period_ms"), 50);
  EXPECT_EQ(c->get_string("clusterer"), "bsoc");
  EXPECT_DOUBLE_EQ(c->get_double("som.alpha"), 0.5);
  EXPECT_TRUE(c->get_bool("learn"));
  EXPECT_EQ(c->get_int_list("rt.cpus"), (std::vector<std::int64_t>{0, 1}));
}

TEST(Config, UnknownKeyNamesFileAndKey) {
  auto c = load_config_text(schema(), "loop:\n  perod_ms: 50\n", "planner.yaml", {});
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, 2);
  EXPECT_NE(c.error().message.find("planner.yaml"), std::string::npos);
  EXPECT_NE(c.error().message.find("unknown key 'loop.perod_ms'"), std::string::npos);
  EXPECT_NE(c.error().message.find("period_ms"), std::string::npos);  // says what is known
}

TEST(Config, WrongTypeNamesKeyAndExpectation) {
  auto c = load_config_text(schema(), "loop: {period_ms: fast}\n", "p.yaml", {});
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, 2);
  EXPECT_NE(c.error().message.find("'loop.period_ms': expected an integer in [1, 10000], got 'fast'"),
            std::string::npos)
      << c.error().message;
  auto b = load_config_text(schema(), "learn: maybe\n", "p.yaml", {});
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("'learn': expected true or false"), std::string::npos);
  auto m = load_config_text(schema(), "loop: 3\n", "p.yaml", {});
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("'loop' must be a mapping"), std::string::npos) << m.error().message;
}

TEST(Config, OutOfRangeAndBadChoice) {
  auto c = load_config_text(schema(), "som:\n  alpha: 1.5\n", "s.yaml", {});
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("'som.alpha': expected a number in [0, 1], got '1.5'"), std::string::npos)
      << c.error().message;
  auto d = load_config_text(schema(), "", "s.yaml", {"clusterer=art"});
  ASSERT_FALSE(d);
  EXPECT_NE(d.error().message.find("--set"), std::string::npos);
  EXPECT_NE(d.error().message.find("one of touzet, kohonen, bsoc"), std::string::npos);
}

TEST(Config, BadYamlAndBadSet) {
  auto c = load_config_text(schema(), "loop: [1, 2\n", "y.yaml", {});
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("not valid YAML"), std::string::npos);
  auto s = load_config_text(schema(), "", "y.yaml", {"novalue"});
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("not key=value"), std::string::npos);
  auto f = load_config(schema(), "/nonexistent/engram.yaml", {});
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, 2);
  EXPECT_NE(f.error().message.find("/nonexistent/engram.yaml"), std::string::npos);
}


// Found by tests/fuzz/fuzz_config (reproducer in tests/fuzz/corpus/fuzz_config):
// valid YAML whose key is itself a list, or a cpu list holding a mapping,
// threw yaml-cpp's bad conversion out of load_config_text.
TEST(Config, AKeyOrListItemThatIsNotAPlainValueIsAnErrorNotAThrow) {
  auto k = load_config_text(schema(), "? [loop, x]\n: 3\n", "k.yaml", {});
  ASSERT_FALSE(k);
  EXPECT_EQ(k.error().code, 2);
  EXPECT_NE(k.error().message.find("k.yaml"), std::string::npos);
  auto l = load_config_text(schema(), "rt:\n  cpus: [0, {a: 1}]\n", "l.yaml", {});
  ASSERT_FALSE(l);
  EXPECT_NE(l.error().message.find("expected plain keys and values"), std::string::npos);
}

namespace {
// A selector with two kinds, each with keys of its own (as camera.source and
// actuator.driver have).
ConfigSchema kinded() {
  ConfigSchema s;
  s.add_string("camera.source", "sim:world.yaml", "KIND:ARG");
  s.add_keys_for("camera.source", "sim", [](ConfigSchema& k) { k.add_double("render.noise", 4.0, 0.0, 100.0, "noise"); });
  s.add_keys_for("camera.source", "v4l2", [](ConfigSchema& k) { k.add_double("camera.retry_s", 10.0, 0.0, 60.0, "retry"); });
  return s;
}
}  // namespace

TEST(Config, AKindsKeysApplyOnlyWhenThatKindIsChosen) {
  auto sim = load_config_text(kinded(), "render:\n  noise: 2\n", "c.yaml", {});
  ASSERT_TRUE(sim) << sim.error().message;
  EXPECT_DOUBLE_EQ(sim.value().get_double("render.noise"), 2.0);
  EXPECT_THROW((void)sim.value().get_double("camera.retry_s"), std::logic_error);  // not offered with sim

  auto v4l2 = load_config_text(kinded(), "", "c.yaml", {"camera.source=v4l2:/dev/video0", "camera.retry_s=5"});
  ASSERT_TRUE(v4l2) << v4l2.error().message;
  EXPECT_DOUBLE_EQ(v4l2.value().get_double("camera.retry_s"), 5.0);
}

TEST(Config, AKeyOfAKindNotChosenIsRefusedNamingTheKind) {
  for (const std::string yaml : {"render:\n  noise: 2\n", "render.noise: 2\n"}) {
    auto c = load_config_text(kinded(), yaml, "c.yaml", {"camera.source=v4l2:/dev/video0"});
    ASSERT_FALSE(c) << yaml;
    EXPECT_EQ(c.error().code, 2);
    EXPECT_NE(c.error().message.find("applies only with camera.source=sim (camera.source is 'v4l2:/dev/video0')"),
              std::string::npos) << c.error().message;
  }
  auto s = load_config_text(kinded(), "", "c.yaml", {"render.noise=2", "camera.source=pattern"});
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("--set: key 'render.noise' applies only with camera.source=sim"), std::string::npos)
      << s.error().message;
  // A key of no kind at all is still an unknown key.
  auto u = load_config_text(kinded(), "", "c.yaml", {"render.nose=2"});
  ASSERT_FALSE(u);
  EXPECT_NE(u.error().message.find("unknown key 'render.nose'"), std::string::npos) << u.error().message;
}

TEST(Config, HelpShowsTheChosenKindsKeysAndNamesTheOthers) {
  const auto shown = kinded().chosen({{"camera.source", "v4l2:/dev/video1"}}).describe();
  EXPECT_NE(shown.find("camera.retry_s"), std::string::npos);
  EXPECT_EQ(shown.find("render.noise   "), std::string::npos);
  EXPECT_NE(shown.find("With camera.source=sim (not chosen), also: render.noise"), std::string::npos) << shown;
  const auto ref = kinded().reference();
  EXPECT_NE(ref.find("| `render.noise` | a number in [0, 100] | `4` | `camera.source=sim` | noise |"), std::string::npos) << ref;
  EXPECT_NE(ref.find("| `camera.retry_s` |"), std::string::npos);
  EXPECT_NE(ref.find("| `camera.source` | a string | `sim:world.yaml` | any |"), std::string::npos) << ref;
}
