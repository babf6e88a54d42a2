#include "engram/runtime/file_transfer.hpp"

#include <fmt/core.h>
#include <openssl/evp.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "engram/runtime/clock.hpp"
#include "engram/runtime/persist.hpp"
#include "engram/runtime/topics.hpp"

namespace engram::rt {
namespace {

constexpr std::size_t kChunk = msg::MAX_CHUNK_BYTES;

Sha256 sha_of_msg(const std::vector<std::uint8_t>& v) {
  Sha256 s{};
  if (v.size() == s.size()) std::memcpy(s.data(), v.data(), s.size());
  return s;
}

bool read_file(const std::string& path, std::vector<std::uint8_t>& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  out.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  return !f.bad();
}

}  // namespace

Sha256 sha256_of(const std::uint8_t* data, std::size_t n) {
  Sha256 s{};
  unsigned int len = 0;
  EVP_Digest(data, n, s.data(), &len, EVP_sha256(), nullptr);
  return s;
}

std::string hex(const Sha256& s) {
  std::string o;
  for (const std::uint8_t b : s) o += fmt::format("{:02x}", b);
  return o;
}

// ---- FileServer ----

Status FileServer::start(Participant& p, const Topic<msg::FileChunk>& out, std::string kind, std::string path) {
  kind_ = std::move(kind);
  path_ = std::move(path);
  Status st;
  if (!((st = requests_.open(p, topics::kFileRequest, Delivery::Queue, 16)) && (st = chunks_.open(p, out)))) return st;
  running_.store(true);
  thread_ = std::thread([this] { run(); });
  return {};
}

void FileServer::stop() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
  requests_.close();
  chunks_.close();
}

void FileServer::run() {
  msg::FileChunk c;
  c.data().reserve(kChunk);
  while (running_.load()) {
    requests_.wait(100'000'000);
    while (msg::FileRequest* r = requests_.front()) {
      const bool mine = r->kind() == kind_;
      const std::uint64_t seq = r->seq();
      requests_.pop();
      if (!mine) continue;
      std::vector<std::uint8_t> file;
      c.seq(seq);
      c.kind(kind_);
      c.offset(0);
      c.data().clear();
      if (!read_file(path_, file)) {
        // No file (yet): total 0 and no SHA-256 say so.
        c.total_bytes(0);
        c.sha256().clear();
        chunks_.write(c);
        continue;
      }
      const Sha256 sha = sha256_of(file.data(), file.size());
      c.total_bytes(file.size());
      c.sha256().assign(sha.begin(), sha.end());
      for (std::size_t at = 0; at < file.size() || (at == 0 && file.empty()); at += kChunk) {
        const std::size_t n = std::min(kChunk, file.size() - at);
        c.offset(at);
        c.data().assign(file.begin() + static_cast<std::ptrdiff_t>(at), file.begin() + static_cast<std::ptrdiff_t>(at + n));
        chunks_.write(c);
        // Keep within the writer's history (Events: 256 samples) until read.
        if ((at / kChunk) % 64 == 63) chunks_.raw()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
        if (file.empty() || !running_.load()) break;
      }
    }
  }
}

// ---- FileReceiver ----

Status FileReceiver::start(Participant& p, const Topic<msg::FileStatus>& status, std::string kind, std::string dest,
                           std::function<void()> done) {
  kind_ = std::move(kind);
  dest_ = std::move(dest);
  done_ = std::move(done);
  // A transfer this component had begun (before a restart) resumes.
  std::ifstream side(dest_ + ".part.sha256");
  std::string h;
  std::uint64_t total = 0;
  const bool hex_ok = side >> h >> total && h.size() == 64 &&
                      std::all_of(h.begin(), h.end(), [](char ch) { return std::isxdigit(static_cast<unsigned char>(ch)) != 0; });
  if (hex_ok && total <= kMaxTransferBytes) {  // a damaged sidecar: the transfer starts over
    for (std::size_t i = 0; i < 32; ++i) sha_[i] = static_cast<std::uint8_t>(std::stoul(h.substr(2 * i, 2), nullptr, 16));
    std::vector<std::uint8_t> part;
    if (read_file(dest_ + ".part", part) && part.size() <= total) {
      total_ = total;
      received_ = part.size();
      active_ = true;
    }
  }
  Status st;
  auto reserve = [](msg::FileChunk& c) { c.data().reserve(kChunk); };
  if (!((st = chunks_.open(p, topics::kFileIn, Delivery::Queue, 64, {}, reserve)) && (st = status_.open(p, status)))) return st;
  if (active_) report(msg::FILE_RECEIVING, "");
  running_.store(true);
  thread_ = std::thread([this] { run(); });
  return {};
}

void FileReceiver::stop() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
  chunks_.close();
  status_.close();
}

void FileReceiver::run() {
  while (running_.load()) {
    chunks_.wait(100'000'000);
    while (msg::FileChunk* c = chunks_.front()) {
      take(*c);
      chunks_.pop();
    }
  }
}

void FileReceiver::report(std::uint32_t state, const std::string& reason) {
  msg::FileStatus s;
  s.kind(kind_);
  s.sha256().assign(sha_.begin(), sha_.end());
  s.total_bytes(total_);
  s.received_bytes(received_);
  s.state(state);
  s.reason(reason.substr(0, 160));
  status_.write(s);
}

void FileReceiver::take(const msg::FileChunk& c) {
  if (c.kind() != kind_) return;  // the other component's
  if (c.sha256().size() != 32 || c.total_bytes() > kMaxTransferBytes || c.offset() > c.total_bytes() ||
      c.data().size() > c.total_bytes() - c.offset()) {
    rejected_.fetch_add(1);
    return;
  }
  const Sha256 sha = sha_of_msg(c.sha256());
  if (!active_ || sha != sha_ || c.total_bytes() != total_) {
    // Another file: it starts over.
    if (c.offset() != 0) return;
    sha_ = sha;
    total_ = c.total_bytes();
    received_ = 0;
    active_ = true;
    std::remove((dest_ + ".part").c_str());
    std::ofstream side(dest_ + ".part.sha256", std::ios::trunc);
    side << hex(sha_) << " " << total_ << "\n";
  }
  if (c.offset() != received_) {  // a repeat, or past a gap: the sender resends from the status
    report(msg::FILE_RECEIVING, "");
    return;
  }
  {
    std::ofstream part(dest_ + ".part", std::ios::binary | std::ios::app);
    part.write(reinterpret_cast<const char*>(c.data().data()), static_cast<std::streamsize>(c.data().size()));
    if (!part.flush()) {
      report(msg::FILE_REFUSED, fmt::format("cannot write {}.part: {}", dest_, std::strerror(errno)));
      active_ = false;
      return;
    }
  }
  received_ += c.data().size();
  if (received_ < total_) return report(msg::FILE_RECEIVING, "");
  std::vector<std::uint8_t> file;
  const bool read = read_file(dest_ + ".part", file);
  std::remove((dest_ + ".part").c_str());
  std::remove((dest_ + ".part.sha256").c_str());
  active_ = false;
  const Sha256 got = read ? sha256_of(file.data(), file.size()) : Sha256{};
  if (!read || got != sha_) {
    report(msg::FILE_REFUSED, fmt::format("refused: its SHA-256 is {}, the sender's {}; {} untouched", hex(got).substr(0, 16),
                                          hex(sha_).substr(0, 16), dest_));
    return;
  }
  const Status written =
      persist::write_file_atomic(dest_ + ".incoming", {{reinterpret_cast<const char*>(file.data()), file.size()}});
  if (!written) return report(msg::FILE_REFUSED, written.error().message);
  report(msg::FILE_SAVED, fmt::format("saved as {}.incoming; used at the next start", dest_));
  if (done_) done_();
}

// ---- the console's side ----

Result<FileBytes> fetch_file(Participant& from, const Topic<msg::FileChunk>& chunks, const std::string& kind, double timeout_s) {
  Writer<msg::FileRequest> req;
  Reader<msg::FileChunk> in;
  Status st;
  auto reserve = [](msg::FileChunk& c) { c.data().reserve(kChunk); };
  if (!((st = req.open(from, topics::kFileRequest)) && (st = in.open(from, chunks, Delivery::Queue, 256, {}, reserve))))
    return st.error();
  const std::int64_t end = monotonic_ns() + static_cast<std::int64_t>(timeout_s * 1e9);
  while ((req.matched() == 0 || in.matched() == 0) && monotonic_ns() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (req.matched() == 0 || in.matched() == 0)
    return make_error(fmt::format("no {} server answered on {} within {:.0f} s (is the component running?)", kind, chunks.name, timeout_s));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // every reader's link up, not only the first
  msg::FileRequest r;
  const std::uint64_t seq = static_cast<std::uint64_t>(realtime_ns());
  r.seq(seq);
  r.kind(kind);
  req.write(r);
  FileBytes f;
  std::uint64_t total = 0;
  bool started = false;
  std::int64_t quiet_end = monotonic_ns() + static_cast<std::int64_t>(timeout_s * 1e9);
  while (monotonic_ns() < quiet_end) {
    in.wait(50'000'000);
    while (msg::FileChunk* c = in.front()) {
      if (c->seq() == seq && c->kind() == kind && c->offset() == f.data.size()) {
        if (!started) {
          started = true;
          total = c->total_bytes();
          if (c->sha256().size() != 32) {
            in.pop();
            return make_error(fmt::format("the robot has no {} file to send yet", kind));
          }
          if (total > kMaxTransferBytes) return make_error(fmt::format("the {} file is {} bytes: larger than a transfer carries", kind, total));
          f.sha256 = sha_of_msg(c->sha256());
          f.data.reserve(total);
        }
        f.data.insert(f.data.end(), c->data().begin(), c->data().end());
        quiet_end = monotonic_ns() + static_cast<std::int64_t>(timeout_s * 1e9);
      }
      in.pop();
    }
    if (started && f.data.size() >= total) break;
  }
  if (!started || f.data.size() != total)
    return make_error(fmt::format("the {} file did not come: {} of {} bytes within {:.0f} s of the last chunk", kind, f.data.size(), total, timeout_s));
  if (sha256_of(f.data.data(), f.data.size()) != f.sha256)
    return make_error(fmt::format("the {} file came damaged (its SHA-256 is not the sender's)", kind));
  return f;
}

Result<msg::FileStatus> push_file(Participant& to, const Topic<msg::FileStatus>& status, const std::string& kind,
                                  const FileBytes& file, const PushOptions& opt) {
  auto say = [&](const std::string& m) { if (opt.say) opt.say(m); };
  Writer<msg::FileChunk> out;
  Reader<msg::FileStatus> st_in;
  Status st;
  if (!((st = out.open(to, topics::kFileIn)) && (st = st_in.open(to, status, Delivery::Latest)))) return st.error();
  const auto wait_ns = static_cast<std::int64_t>(opt.timeout_s * 1e9);
  std::int64_t end = monotonic_ns() + wait_ns;
  // Two readers of hri/file on a robot, the clustering's and the planner's:
  // the second is given a second after the first.
  while (out.matched() == 0 && monotonic_ns() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (out.matched() == 0) return make_error(fmt::format("no receiver of hri/file within {:.0f} s (is the robot running?)", opt.timeout_s));
  end = monotonic_ns() + 1'000'000'000;
  while (out.matched() < 2 && monotonic_ns() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  // What the receiver has of this file (its status is latched).
  std::uint64_t from = 0;
  end = monotonic_ns() + 1'000'000'000;
  bool have_status = false;
  while (!have_status && monotonic_ns() < end) {
    have_status = st_in.read_latest() == ReadStatus::NewData || st_in.received() > 0;
    if (!have_status) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (have_status) {
    const msg::FileStatus& s = st_in.latest();
    if (sha_of_msg(s.sha256()) == file.sha256 && s.total_bytes() == file.data.size()) {
      if (s.state() == msg::FILE_RECEIVING && s.received_bytes() > 0 && s.received_bytes() % kChunk == 0) {
        from = s.received_bytes();
        say(fmt::format("the robot has {} of {} bytes of this {} file: resuming", from, file.data.size(), kind));
      } else if (s.state() == msg::FILE_SAVED) {
        say(fmt::format("the robot already has this {} file", kind));
        return s;
      }
    }
  }
  msg::FileChunk c;
  c.data().reserve(kChunk);
  c.kind(kind);
  c.total_bytes(file.data.size());
  c.sha256().assign(file.sha256.begin(), file.sha256.end());
  std::size_t sent = 0;
  for (std::uint64_t at = from; at < file.data.size() || (at == 0 && file.data.empty()); at += kChunk) {
    if (opt.max_chunks && sent == opt.max_chunks)
      return make_error(fmt::format("stopped after {} chunks ({} of {} bytes), as asked", sent, at, file.data.size()));
    const std::size_t n = std::min<std::size_t>(kChunk, file.data.size() - at);
    c.offset(at);
    c.data().assign(file.data.begin() + static_cast<std::ptrdiff_t>(at), file.data.begin() + static_cast<std::ptrdiff_t>(at + n));
    if (opt.flip_byte >= 0 && static_cast<std::uint64_t>(opt.flip_byte) >= at && static_cast<std::uint64_t>(opt.flip_byte) < at + n)
      c.data()[static_cast<std::size_t>(opt.flip_byte - static_cast<std::int64_t>(at))] ^= 0xFF;
    if (!out.write(c)) return make_error("cannot write hri/file");
    ++sent;
    // Stop and wait: the next chunk once this one is in.
    end = monotonic_ns() + wait_ns;
    for (;;) {
      if (st_in.read_latest() == ReadStatus::NewData) {
        const msg::FileStatus& s = st_in.latest();
        if (sha_of_msg(s.sha256()) == file.sha256) {
          if (s.state() != msg::FILE_RECEIVING) return s;
          if (s.received_bytes() >= at + n) break;
        }
      }
      if (monotonic_ns() > end) return make_error(fmt::format("the robot did not take the chunk at byte {} within {:.0f} s", at, opt.timeout_s));
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (file.data.empty()) break;
  }
  return make_error("the robot took every chunk but did not say it saved the file");
}

Result<bool> adopt_incoming(const std::string& dest) {
  const std::string in = dest + ".incoming";
  if (access(in.c_str(), F_OK) != 0) return false;
  if (access(dest.c_str(), F_OK) == 0 && std::rename(dest.c_str(), (dest + ".previous").c_str()) != 0)
    return make_error(fmt::format("cannot keep {} as {}.previous: {}", dest, dest, std::strerror(errno)));
  if (std::rename(in.c_str(), dest.c_str()) != 0)
    return make_error(fmt::format("cannot use {}: {}", in, std::strerror(errno)));
  return true;
}

Status FileExchange::adopt(const std::string& file, const std::string& program) {
  auto r = adopt_incoming(file);
  if (!r) return r.error();
  if (*r) fmt::print("{}: using {}, which came from the operator (the file it replaces is {}.previous)\n", program, file, file);
  return {};
}

Status FileExchange::start(Participant& p, const Topic<msg::FileChunk>& out, const Topic<msg::FileStatus>& status,
                           const std::string& kind, const std::string& file, const std::string& program) {
  if (auto st = server_.start(p, out, kind, file); !st) return st;
  return receiver_.start(p, status, kind, file, [this, file, program] {
    fmt::print("{}: a new {} came from the operator, saved as {}.incoming; stopping to start again with it\n", program,
               file, file);
    std::fflush(stdout);
    arrived_.store(true, std::memory_order_relaxed);
  });
}

void FileExchange::stop() {
  receiver_.stop();
  server_.stop();
}

}  // namespace engram::rt
