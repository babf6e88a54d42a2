#pragma once
// engram-test-intruder's modes. Each returns the exit code.
#include <cstdint>
#include <string>

#include "engram/runtime/dds.hpp"
#include "engram/runtime/msgs.hpp"

namespace engram::intruder {

inline constexpr std::uint64_t kMarker = 1ull << 62;  // the intruder's decision seqs start here

/// Publishes planner/command with each action of `script` (comma-separated) in turn, `gap` s apart.
int run_script(rt::Participant& p, const std::string& script, double gap);
struct ObserveOptions {
  double seconds = 5;          ///< how long to count
  std::string ready_file;      ///< when set: first wait for every link, then create this file
  double match_timeout = 20;   ///< the longest wait for the links (s)
};
/// Counts what reached the robot's topics and prints it, with each link's time to its first sample.
int run_observe(rt::Participant& p, rt::Reader<msg::Frame>& frames, const ObserveOptions& opt);
/// Writes marked planner/command and hri/override at 50 Hz for `seconds`.
int run_intrude(rt::Participant& p, rt::Reader<msg::Frame>& frames, double seconds);

}  // namespace engram::intruder
