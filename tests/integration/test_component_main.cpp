// engram-test-component: the smallest real component, for tests of the
// runtime's command line, config validation, lifecycle and launcher.
#include <fmt/core.h>

#include "engram/runtime/component.hpp"

namespace {
class TestComponent final : public engram::rt::Component {
 public:
  TestComponent() : Component("test") {}
  engram::Status on_configure(const engram::Config& cfg) override {
    max_cycles_ = static_cast<std::uint64_t>(cfg.get_int("test.cycles"));
    if (cfg.get_bool("test.fail_configure")) return engram::make_error("asked to fail (test.fail_configure)");
    fmt::print("configured gain={} mode={}\n", cfg.get_double("test.gain"), cfg.get_string("test.mode"));
    std::fflush(stdout);
    return {};
  }
  engram::rt::CycleResult on_cycle(const engram::rt::CycleInfo& info) override {
    if (max_cycles_ && info.cycle + 1 >= max_cycles_) {
      stopped_by_count_ = true;
      request_stop();
    }
    return engram::rt::CycleResult::Continue;
  }
  void on_cleanup() override {
    fmt::print("cleanup after {} cycles\n", loop()->stats().cycles.load());
    std::fflush(stdout);
  }

 private:
  std::uint64_t max_cycles_ = 0;
  bool stopped_by_count_ = false;
};
}  // namespace

int main(int argc, char** argv) {
  auto schema = engram::rt::Component::base_schema(10'000);
  schema.add_int("test.cycles", 0, 0, 1'000'000, "stop after this many cycles (0 = run until signalled)");
  schema.add_double("test.gain", 1.0, 0.0, 10.0, "a number with a range");
  schema.add_string("test.mode", "a", "a choice", {"a", "b"});
  schema.add_bool("test.fail_configure", false, "make configure fail");
  TestComponent c;
  return engram::rt::run_component(c, schema, argc, argv, "runtime test component");
}
