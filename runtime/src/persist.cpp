#include "engram/runtime/persist.hpp"

#include <fcntl.h>
#include <fmt/core.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <filesystem>

namespace engram::persist {
namespace {

constexpr char kMagic[8] = {'E', 'N', 'G', 'R', 'A', 'M', '\r', '\n'};
constexpr std::size_t kKindLen = 16;
constexpr std::size_t kHeader = sizeof(kMagic) + 4 + kKindLen + 8 + 4;

Status write_all(int fd, const char* p, std::size_t n, const std::string& path) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return make_error(fmt::format("cannot write {}: {}", path, std::strerror(errno)));
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return {};
}

}  // namespace

std::uint32_t crc32(const char* data, std::size_t n) {
  uLong c = ::crc32(0L, Z_NULL, 0);
  while (n > 0) {
    const auto chunk = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    c = ::crc32(c, reinterpret_cast<const Bytef*>(data), chunk);
    data += chunk;
    n -= chunk;
  }
  return static_cast<std::uint32_t>(c);
}

Status save_atomic(const std::string& path, const std::string& kind, const std::vector<char>& payload) {
  if (kind.size() > kKindLen) return make_error("memory file kind too long: " + kind);
  std::vector<char> head(kHeader, 0);
  char* p = head.data();
  std::memcpy(p, kMagic, sizeof kMagic);
  p += sizeof kMagic;
  const std::uint32_t version = kFormatVersion;
  std::memcpy(p, &version, 4);
  p += 4;
  std::memcpy(p, kind.data(), kind.size());
  p += kKindLen;
  const std::uint64_t size = payload.size();
  std::memcpy(p, &size, 8);
  p += 8;
  const std::uint32_t crc = crc32(payload.data(), payload.size());
  std::memcpy(p, &crc, 4);

  return write_file_atomic(path, {{head.data(), head.size()}, {payload.data(), payload.size()}});
}

Status write_file_atomic(const std::string& path, std::initializer_list<std::pair<const char*, std::size_t>> parts) {
  const std::filesystem::path target(path);
  // A state folder that is not there yet (ENGRAM_STATE_DIR on a fresh
  // machine) is made: a save must not fail for want of it.
  if (target.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(target.parent_path(), ec);
    if (ec) return make_error(fmt::format("cannot create the folder {} for {}: {}", target.parent_path().string(), path, ec.message()));
  }
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return make_error(fmt::format("cannot create {}: {}", tmp, std::strerror(errno)));
  Status st;
  for (const auto& [data, n] : parts)
    if (st) st = write_all(fd, data, n, tmp);
  if (st && ::fsync(fd) != 0) st = make_error(fmt::format("fsync {}: {}", tmp, std::strerror(errno)));
  ::close(fd);
  if (st && ::rename(tmp.c_str(), path.c_str()) != 0) {
    st = make_error(fmt::format("cannot rename {} to {}: {}", tmp, path, std::strerror(errno)));
  }
  if (!st) {
    ::unlink(tmp.c_str());
    return st;
  }
  // Make the rename itself durable.
  const auto dir = target.has_parent_path() ? target.parent_path().string() : std::string(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  return {};
}

Result<std::vector<char>> load_blob(const std::string& path, const std::string& kind) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return make_error(fmt::format("memory file {} cannot be read: {}", path, std::strerror(errno)));
  std::vector<char> all;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      ::close(fd);
      return make_error(fmt::format("memory file {} cannot be read: {}", path, std::strerror(errno)));
    }
    if (n == 0) break;
    all.insert(all.end(), buf, buf + n);
  }
  ::close(fd);
  return parse_blob(all.data(), all.size(), kind, path);
}

Result<std::vector<char>> parse_blob(const char* data, std::size_t n, const std::string& kind, const std::string& path) {
  if (n < sizeof kMagic || std::memcmp(data, kMagic, sizeof kMagic) != 0) {
    return make_error(fmt::format("memory file {} is not an engram memory file (bad magic)", path));
  }
  if (n < kHeader) return make_error(fmt::format("memory file {} is truncated (header incomplete)", path));
  const char* p = data + sizeof kMagic;
  std::uint32_t version = 0;
  std::memcpy(&version, p, 4);
  p += 4;
  if (version != kFormatVersion) {
    return make_error(fmt::format("memory file {} has format version {}, this build reads version {}{}", path, version,
                                  kFormatVersion,
                                  version < kFormatVersion
                                      ? " (an older memory: it cannot be converted, move it away and let the robot learn anew)"
                                      : " (written by a newer engram)"));
  }
  std::string file_kind(p, strnlen(p, kKindLen));
  p += kKindLen;
  std::uint64_t size = 0;
  std::memcpy(&size, p, 8);
  p += 8;
  std::uint32_t crc = 0;
  std::memcpy(&crc, p, 4);
  if (n - kHeader < size) {
    return make_error(fmt::format("memory file {} is truncated: {} payload bytes of {}", path, n - kHeader, size));
  }
  if (n - kHeader > size) {
    return make_error(fmt::format("memory file {} has {} bytes of trailing garbage", path, n - kHeader - size));
  }
  if (crc32(data + kHeader, size) != crc) {
    return make_error(fmt::format("memory file {} is corrupted (checksum mismatch)", path));
  }
  if (file_kind != kind) {
    return make_error(fmt::format("memory file {} holds a '{}', expected a '{}'", path, file_kind, kind));
  }
  return std::vector<char>(data + kHeader, data + n);
}

}  // namespace engram::persist
