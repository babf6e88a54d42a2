#pragma once
// A minimal MCAP writer (https://mcap.dev/spec, format version 0), written
// from the specification: Header; Schema and Channel records as they are
// first used; Messages in uncompressed Chunks, each followed by its Message
// Index records; then Data End, a Summary (schemas, channels, statistics,
// chunk indexes), Summary Offsets, Footer and the closing magic.
// A file cut short (a recorder killed) keeps every chunk written before the
// cut readable by a streaming reader. Not real-time safe (a tool's code).
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "engram/runtime/result.hpp"

namespace engram::record {

class McapWriter {
 public:
  McapWriter() = default;
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;
  ~McapWriter();

  /// Creates the file and writes the header. `chunk_bytes`: a chunk is
  /// closed once its records reach this size.
  Status open(const std::string& path, const std::string& library, std::size_t chunk_bytes = 1 << 20);
  /// A schema (encoding "ros2msg", "omgidl", ...); returns its id (>= 1).
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  /// A channel on a schema; message_encoding "cdr" for DDS samples.
  std::uint16_t add_channel(std::uint16_t schema, const std::string& topic, const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// One message (its serialized bytes); times in ns since the epoch.
  Status write(std::uint16_t channel, std::uint64_t log_time, std::uint64_t publish_time, const std::uint8_t* data, std::size_t n);
  /// Writes the open chunk out (and flushes the file).
  Status flush();
  /// Flushes, writes the summary and footer, closes. Idempotent.
  Status close();

  std::uint64_t messages() const noexcept { return message_count_; }
  std::uint64_t bytes_written() const noexcept { return offset_; }

 private:
  struct ChunkIndex {
    std::uint64_t start = 0, end = 0, offset = 0, length = 0, index_length = 0, size = 0;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };
  Status put(const std::vector<std::uint8_t>& b);
  std::vector<std::uint8_t> record(std::uint8_t op, const std::vector<std::uint8_t>& body) const;

  std::FILE* f_ = nullptr;
  std::string path_;
  std::size_t chunk_bytes_ = 1 << 20;
  std::uint64_t offset_ = 0;
  std::vector<std::uint8_t> chunk_;  // the open chunk's records
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  // channel -> (time, offset)
  std::vector<std::vector<std::uint8_t>> schema_records_, channel_records_;
  std::vector<ChunkIndex> chunks_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::map<std::uint16_t, std::uint32_t> sequence_;
  std::uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
};

}  // namespace engram::record
