// The command line and config errors through a real component binary
// (which creates a DDS participant: labelled dds, outside the TSan run).
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "../support/run_command.hpp"

namespace {
auto run = engram::test::run_command;
std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}
}  // namespace

// The same errors through a real binary: exit code 2 and the key named.
TEST(ConfigBinary, EachErrorKindExitsTwoNamingTheKey) {
  const std::string bin = ENGRAM_TEST_COMPONENT_BIN;
  const auto unknown = write_file("unknown.yaml", "test:\n  gian: 2\n");
  auto r = run(bin + " --config " + unknown);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("unknown key 'test.gian'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(unknown), std::string::npos) << r.out;

  const auto type = write_file("type.yaml", "test:\n  cycles: many\n");
  r = run(bin + " --config " + type);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("'test.cycles': expected an integer"), std::string::npos) << r.out;

  r = run(bin + " --set test.gain=11");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("'test.gain': expected a number in [0, 10], got '11'"), std::string::npos) << r.out;

  r = run(bin + " --set loop.period_us=5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("loop.period_us"), std::string::npos) << r.out;

  r = run(bin + " --bogus-flag --set");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--set needs a value"), std::string::npos) << r.out;
}

TEST(ConfigBinary, HelpVersionAndCleanRun) {
  const std::string bin = ENGRAM_TEST_COMPONENT_BIN;
  auto r = run(bin + " --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("test.gain"), std::string::npos);
  EXPECT_NE(r.out.find("loop.period_us"), std::string::npos);
  r = run(bin + " --version");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("engram-test"), std::string::npos);
  r = run(bin + " --set test.cycles=20 --set test.mode=b");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("mode=b"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cleanup after 20 cycles"), std::string::npos) << r.out;
  r = run(bin + " --set test.fail_configure=true");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("configure failed: asked to fail"), std::string::npos) << r.out;
}
