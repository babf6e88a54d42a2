#include "engram/record/mcap_writer.hpp"

#include <fmt/core.h>
#include <zlib.h>

#include <cerrno>
#include <cstring>

namespace engram::record {
namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B, kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};

// Little-endian primitives and MCAP's length-prefixed strings and maps.
struct Buf {
  std::vector<std::uint8_t> b;
  template <typename T>
  Buf& num(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i) b.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * i)));
    return *this;
  }
  Buf& str(const std::string& s) {
    num<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
    return *this;
  }
  Buf& bytes32(const std::string& s) { return str(s); }
  Buf& raw(const std::uint8_t* p, std::size_t n) {
    b.insert(b.end(), p, p + n);
    return *this;
  }
};

}  // namespace

McapWriter::~McapWriter() { (void)close(); }

std::vector<std::uint8_t> McapWriter::record(std::uint8_t op, const std::vector<std::uint8_t>& body) const {
  Buf r;
  r.num<std::uint8_t>(op).num<std::uint64_t>(body.size()).raw(body.data(), body.size());
  return r.b;
}

Status McapWriter::put(const std::vector<std::uint8_t>& b) {
  if (!f_) return make_error("the MCAP file is not open");
  if (std::fwrite(b.data(), 1, b.size(), f_) != b.size()) {
    return make_error(fmt::format("cannot write {}: {}", path_, std::strerror(errno)));
  }
  offset_ += b.size();
  return {};
}

Status McapWriter::open(const std::string& path, const std::string& library, std::size_t chunk_bytes) {
  path_ = path;
  chunk_bytes_ = chunk_bytes;
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) return make_error(fmt::format("cannot create {}: {}", path, std::strerror(errno)));
  if (auto st = put(std::vector<std::uint8_t>(kMagic, kMagic + 8)); !st) return st;
  Buf h;
  h.str("").str(library);  // profile: none (not a ROS 1/2 bag profile), library
  return put(record(kHeader, h.b));
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  const auto id = static_cast<std::uint16_t>(schema_records_.size() + 1);
  Buf s;
  s.num<std::uint16_t>(id).str(name).str(encoding).bytes32(data);
  schema_records_.push_back(record(kSchema, s.b));
  (void)put(schema_records_.back());  // in the data section too, before its first message
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema, const std::string& topic, const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  const auto id = static_cast<std::uint16_t>(channel_records_.size() + 1);
  Buf m;
  for (const auto& [k, v] : metadata) m.str(k).str(v);
  Buf c;
  c.num<std::uint16_t>(id).num<std::uint16_t>(schema).str(topic).str(message_encoding);
  c.num<std::uint32_t>(static_cast<std::uint32_t>(m.b.size())).raw(m.b.data(), m.b.size());
  channel_records_.push_back(record(kChannel, c.b));
  (void)put(channel_records_.back());
  channel_counts_[id] = 0;
  return id;
}

Status McapWriter::write(std::uint16_t channel, std::uint64_t log_time, std::uint64_t publish_time, const std::uint8_t* data,
                         std::size_t n) {
  if (!f_) return make_error("the MCAP file is not open");
  if (chunk_.empty()) chunk_start_ = chunk_end_ = log_time;
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  chunk_index_[channel].emplace_back(log_time, chunk_.size());
  Buf m;
  m.num<std::uint16_t>(channel).num<std::uint32_t>(sequence_[channel]++).num<std::uint64_t>(log_time).num<std::uint64_t>(publish_time);
  m.raw(data, n);
  const auto rec = record(kMessage, m.b);
  chunk_.insert(chunk_.end(), rec.begin(), rec.end());
  ++channel_counts_[channel];
  if (message_count_ == 0 || log_time < first_time_) first_time_ = log_time;
  last_time_ = std::max(last_time_, log_time);
  ++message_count_;
  if (chunk_.size() >= chunk_bytes_) return flush();
  return {};
}

Status McapWriter::flush() {
  if (!f_) return {};
  if (!chunk_.empty()) {
    ChunkIndex ci;
    ci.start = chunk_start_;
    ci.end = chunk_end_;
    ci.offset = offset_;
    ci.size = chunk_.size();
    Buf c;
    const auto crc = static_cast<std::uint32_t>(crc32(0L, chunk_.data(), static_cast<uInt>(chunk_.size())));
    c.num<std::uint64_t>(chunk_start_).num<std::uint64_t>(chunk_end_).num<std::uint64_t>(chunk_.size()).num<std::uint32_t>(crc);
    c.str("");  // no compression
    c.num<std::uint64_t>(chunk_.size()).raw(chunk_.data(), chunk_.size());
    const auto rec = record(kChunk, c.b);
    if (auto st = put(rec); !st) return st;
    ci.length = rec.size();
    const std::uint64_t index_start = offset_;
    for (const auto& [channel, entries] : chunk_index_) {
      Buf mi;
      mi.num<std::uint16_t>(channel).num<std::uint32_t>(static_cast<std::uint32_t>(entries.size() * 16));
      for (const auto& [t, o] : entries) mi.num<std::uint64_t>(t).num<std::uint64_t>(o);
      ci.index_offsets[channel] = offset_;
      if (auto st = put(record(kMessageIndex, mi.b)); !st) return st;
    }
    ci.index_length = offset_ - index_start;
    chunks_.push_back(ci);
    chunk_.clear();
    chunk_index_.clear();
  }
  if (std::fflush(f_) != 0) return make_error(fmt::format("cannot write {}: {}", path_, std::strerror(errno)));
  return {};
}

Status McapWriter::close() {
  if (!f_) return {};
  Status st = flush();
  if (st) st = put(record(kDataEnd, Buf().num<std::uint32_t>(0).b));  // data section CRC not computed (0)
  const std::uint64_t summary_start = offset_;
  std::vector<std::pair<std::uint8_t, std::pair<std::uint64_t, std::uint64_t>>> groups;
  auto group = [&](std::uint8_t op, const std::vector<std::vector<std::uint8_t>>& recs) {
    if (recs.empty() || !st) return;
    const std::uint64_t start = offset_;
    for (const auto& r : recs)
      if (st) st = put(r);
    groups.push_back({op, {start, offset_ - start}});
  };
  group(kSchema, schema_records_);
  group(kChannel, channel_records_);
  Buf s;
  s.num<std::uint64_t>(message_count_).num<std::uint16_t>(static_cast<std::uint16_t>(schema_records_.size()));
  s.num<std::uint32_t>(static_cast<std::uint32_t>(channel_records_.size())).num<std::uint32_t>(0).num<std::uint32_t>(0);
  s.num<std::uint32_t>(static_cast<std::uint32_t>(chunks_.size())).num<std::uint64_t>(first_time_).num<std::uint64_t>(last_time_);
  Buf counts;
  for (const auto& [ch, n] : channel_counts_) counts.num<std::uint16_t>(ch).num<std::uint64_t>(n);
  s.num<std::uint32_t>(static_cast<std::uint32_t>(counts.b.size())).raw(counts.b.data(), counts.b.size());
  group(kStatistics, {record(kStatistics, s.b)});
  std::vector<std::vector<std::uint8_t>> cis;
  for (const ChunkIndex& c : chunks_) {
    Buf offs;
    for (const auto& [ch, o] : c.index_offsets) offs.num<std::uint16_t>(ch).num<std::uint64_t>(o);
    Buf ci;
    ci.num<std::uint64_t>(c.start).num<std::uint64_t>(c.end).num<std::uint64_t>(c.offset).num<std::uint64_t>(c.length);
    ci.num<std::uint32_t>(static_cast<std::uint32_t>(offs.b.size())).raw(offs.b.data(), offs.b.size());
    ci.num<std::uint64_t>(c.index_length).str("").num<std::uint64_t>(c.size).num<std::uint64_t>(c.size);
    cis.push_back(record(kChunkIndex, ci.b));
  }
  group(kChunkIndex, cis);
  const std::uint64_t offsets_start = offset_;
  for (const auto& [op, range] : groups) {
    Buf so;
    so.num<std::uint8_t>(op).num<std::uint64_t>(range.first).num<std::uint64_t>(range.second);
    if (st) st = put(record(kSummaryOffset, so.b));
  }
  Buf footer;
  footer.num<std::uint64_t>(summary_start).num<std::uint64_t>(groups.empty() ? 0 : offsets_start).num<std::uint32_t>(0);
  if (st) st = put(record(kFooter, footer.b));
  if (st) st = put(std::vector<std::uint8_t>(kMagic, kMagic + 8));
  if (std::fclose(f_) != 0 && st) st = make_error(fmt::format("cannot close {}: {}", path_, std::strerror(errno)));
  f_ = nullptr;
  return st;
}

}  // namespace engram::record
