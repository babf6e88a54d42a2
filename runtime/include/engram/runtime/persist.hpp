#pragma once
// Memory files: a versioned, checksummed container written atomically.
//
//   magic "ENGRAM\r\n" | u32 format version | char[16] kind | u64 payload size
//   | u32 CRC-32 of payload | payload
//
// save_atomic() writes a temp file beside the target, fsyncs it, renames it
// over the target and fsyncs the folder, so a crash leaves either the old
// file or the new one. load_blob() refuses a file that is truncated,
// corrupted (checksum), of another format version or of another kind, with
// a message saying which, and never modifies it. Not real-time safe.
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <string>
#include <utility>
#include <type_traits>
#include <vector>

#include "engram/runtime/result.hpp"

namespace engram::persist {

// 2: the clusterer records what its feature vectors mean (size, colour,
//    normalisation), so a memory is never read with other features.
inline constexpr std::uint32_t kFormatVersion = 2;

/// Little-endian-as-host binary writer (the file records nothing about
/// endianness: memory files move between machines of one architecture).
class BlobWriter {
 public:
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  template <typename T>
  void put_array(const T* data, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(n);
    const auto* p = reinterpret_cast<const char*>(data);
    bytes_.insert(bytes_.end(), p, p + n * sizeof(T));
  }
  void put_string(const std::string& s) { put_array(s.data(), s.size()); }
  const std::vector<char>& bytes() const { return bytes_; }

 private:
  std::vector<char> bytes_;
};

/// Bounds-checked reader: every read past the end is an error, not a crash.
class BlobReader {
 public:
  BlobReader(const char* data, std::size_t size, std::string what) : p_(data), end_(data + size), what_(std::move(what)) {}
  template <typename T>
  Status get(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (static_cast<std::size_t>(end_ - p_) < sizeof(T)) return truncated();
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
    return {};
  }
  /// Reads an array written by put_array; refuses one longer than max_n.
  template <typename T>
  Status get_array(std::vector<T>& out, std::size_t max_n) {
    std::uint64_t n = 0;
    if (auto st = get(n); !st) return st;
    if (n > max_n) return make_error(what_ + ": an array claims " + std::to_string(n) + " elements, more than the " +
                                     std::to_string(max_n) + " allowed");
    if (static_cast<std::uint64_t>(end_ - p_) < n * sizeof(T)) return truncated();
    out.resize(static_cast<std::size_t>(n));
    // An empty array: out.data() may be null, and memcpy from or to null is undefined even for 0 bytes.
    if (n > 0) std::memcpy(out.data(), p_, static_cast<std::size_t>(n) * sizeof(T));
    p_ += n * sizeof(T);
    return {};
  }
  Status get_string(std::string& s, std::size_t max_n = 4096) {
    std::vector<char> v;
    if (auto st = get_array(v, max_n); !st) return st;
    s.assign(v.begin(), v.end());
    return {};
  }
  bool at_end() const { return p_ == end_; }
  const std::string& what() const { return what_; }

 private:
  Status truncated() const { return make_error(what_ + ": payload ends early (truncated or damaged)"); }
  const char* p_;
  const char* end_;
  std::string what_;
};

/// CRC-32 (zlib's).
std::uint32_t crc32(const char* data, std::size_t n);

/// Wraps `payload` in the container and writes it atomically to `path`.
/// On failure the previous file at `path` is untouched.
Status save_atomic(const std::string& path, const std::string& kind, const std::vector<char>& payload);

/// Writes `parts`, one after the other, to `path` through a temporary file
/// that is fsynced and renamed (the folder made if missing, the rename made
/// durable). On failure the previous file at `path` is untouched.
Status write_file_atomic(const std::string& path, std::initializer_list<std::pair<const char*, std::size_t>> parts);

/// Reads `path`, checks magic, version, size, checksum and kind; returns the payload.
Result<std::vector<char>> load_blob(const std::string& path, const std::string& kind);
/// The same checks on a file's bytes already in memory; `path` names it in messages.
Result<std::vector<char>> parse_blob(const char* data, std::size_t n, const std::string& kind, const std::string& path);

}  // namespace engram::persist
