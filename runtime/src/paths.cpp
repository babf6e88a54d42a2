#include "engram/runtime/paths.hpp"

#include <cstdlib>
#include <filesystem>

#include "engram/version.hpp"

namespace engram::rt {

std::string data_file(const std::string& relative) {
  std::error_code ec;
  if (const char* env = std::getenv("ENGRAM_CONFIG_DIR"); env && *env) return std::string(env) + "/" + relative;
  const std::string source = std::string(kSourceDir) + "/" + relative;
  if (std::filesystem::exists(source, ec)) return source;
  return std::string(kInstallDataDir) + "/" + relative;
}

}  // namespace engram::rt
