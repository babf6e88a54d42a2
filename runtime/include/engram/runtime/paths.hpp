#pragma once
// Where the files a binary reads by default are (config/dds/local.xml,
// config/worlds/default.yaml, ...): ENGRAM_CONFIG_DIR when set, else the
// source tree the binary was built from (a development build), else
// PREFIX/share/engram (an installed one). Not real-time safe.
#include <string>

namespace engram::rt {

/// The path of `relative` (for example "config/dds/local.xml").
std::string data_file(const std::string& relative);

}  // namespace engram::rt
