#pragma once
// A component's file between robots, through the console (engram-console
// map copy): the robot that has it serves it (FileServer), the console
// fetches it (fetch_file) and pushes it to the other robot (push_file),
// whose component takes it (FileReceiver) into FILE.incoming once its
// SHA-256 checks out, and uses it at its next start (adopt_incoming).
// A push resumes from what the receiver already has of the same file; a
// file whose SHA-256 differs is refused, the receiver's file untouched.
// None of it is real-time safe: each side runs on its own thread.
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "engram/runtime/dds.hpp"
#include "engram/runtime/result.hpp"

namespace engram::rt {

/// The largest file a transfer carries (larger: refused).
inline constexpr std::uint64_t kMaxTransferBytes = 1ull << 30;

using Sha256 = std::array<std::uint8_t, 32>;
/// Not real-time safe.
Sha256 sha256_of(const std::uint8_t* data, std::size_t n);
/// Not real-time safe. 64 hex digits.
std::string hex(const Sha256& s);

struct FileBytes {
  std::vector<std::uint8_t> data;
  Sha256 sha256{};
};

/// On the robot that has the file. Not real-time safe.
class FileServer {
 public:
  FileServer() = default;
  FileServer(const FileServer&) = delete;
  FileServer& operator=(const FileServer&) = delete;
  ~FileServer() { stop(); }
  /// Answers hri/file_request for `kind` with the file at `path` as it is
  /// on disk then, in chunks on `out`.
  Status start(Participant& p, const Topic<msg::FileChunk>& out, std::string kind, std::string path);
  void stop();

 private:
  void run();
  Reader<msg::FileRequest> requests_;
  Writer<msg::FileChunk> chunks_;
  std::string kind_, path_;
  std::thread thread_;
  std::atomic<bool> running_{false};
};

/// On the robot that gets the file. Not real-time safe.
class FileReceiver {
 public:
  FileReceiver() = default;
  FileReceiver(const FileReceiver&) = delete;
  FileReceiver& operator=(const FileReceiver&) = delete;
  ~FileReceiver() { stop(); }
  /// Takes hri/file chunks of `kind`, in order, into DEST.part (kept with
  /// DEST.part.sha256 across restarts, so a transfer of the same file
  /// resumes), reporting on `status`. When the whole file's SHA-256 is the
  /// sender's, it becomes DEST.incoming (written and renamed, so never half)
  /// and `done` is called (on this object's thread); otherwise it is refused
  /// and deleted, DEST untouched.
  Status start(Participant& p, const Topic<msg::FileStatus>& status, std::string kind, std::string dest,
               std::function<void()> done);
  void stop();
  /// Chunks refused as impossible (another kind, out of range, too large).
  std::uint64_t rejected() const { return rejected_.load(); }

 private:
  void run();
  void take(const msg::FileChunk& c);
  void report(std::uint32_t state, const std::string& reason);
  Reader<msg::FileChunk> chunks_;
  Writer<msg::FileStatus> status_;
  std::string kind_, dest_;
  std::function<void()> done_;
  Sha256 sha_{};
  std::uint64_t total_ = 0, received_ = 0;
  bool active_ = false;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> rejected_{0};
};

/// Not real-time safe. The console's side: asks the component behind
/// `chunks` (memory/file or planner/file, on `from`) for its file.
Result<FileBytes> fetch_file(Participant& from, const Topic<msg::FileChunk>& chunks, const std::string& kind, double timeout_s);

struct PushOptions {
  double timeout_s = 10;                       // for each answer of the receiver
  std::size_t max_chunks = 0;                  // stop after this many (0: all); to show resuming
  std::int64_t flip_byte = -1;                 // send this byte flipped; to show the check
  std::function<void(const std::string&)> say;  // progress lines
};

/// Not real-time safe. The console's side: sends `file` to the component
/// whose status is `status` (on `to`), from what it already has of it.
/// The receiver's last status (FILE_SAVED or FILE_REFUSED), or an error.
Result<msg::FileStatus> push_file(Participant& to, const Topic<msg::FileStatus>& status, const std::string& kind,
                                  const FileBytes& file, const PushOptions& opt);

/// A component's file on the wire, both ways: served to the console and
/// taken from it. The component uses adopt() before it loads the file,
/// start() once configured, and stops (exit 1: its service manager starts
/// it again, with the file) when arrived() says a new one is saved.
class FileExchange {
 public:
  /// Not real-time safe. adopt_incoming, saying on stdout what it did.
  static Status adopt(const std::string& file, const std::string& program);
  /// Not real-time safe. Serves `file` on `out`, receives into it with
  /// `status` (kind: "memory" or "chain").
  Status start(Participant& p, const Topic<msg::FileChunk>& out, const Topic<msg::FileStatus>& status, const std::string& kind,
               const std::string& file, const std::string& program);
  void stop();
  /// Real-time safe: a file came and is saved for the next start.
  bool arrived() const noexcept { return arrived_.load(std::memory_order_relaxed); }

 private:
  FileServer server_;
  FileReceiver receiver_;
  std::atomic<bool> arrived_{false};
};

/// Not real-time safe. At start, before DEST is loaded: when DEST.incoming
/// exists it becomes DEST, the file it replaces kept as DEST.previous.
/// True when it did; an error when a rename fails (nothing lost).
Result<bool> adopt_incoming(const std::string& dest);

}  // namespace engram::rt
