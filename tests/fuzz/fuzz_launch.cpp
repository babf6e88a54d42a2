// Launch files: components, binaries, configs, restart policies. Parsing only:
// nothing is started.
#include <cstddef>
#include <cstdint>
#include <string>

#include "launcher.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)engram::launch::load_launch_text(text, "/nonexistent-fuzz-dir/fuzz.yaml", "/nonexistent-fuzz-dir");
  return 0;
}
