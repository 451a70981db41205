#include "core/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <mutex>
#include <string>

#include "core/errors.h"

namespace glovebake {
namespace {

// Temporaries the interrupt handler removes: fixed storage, so the handler touches only
// memory that exists for the whole process and calls only async-signal-safe functions.
constexpr int kSlots = 64;
constexpr std::size_t kPathBytes = 4096;
std::array<std::atomic<bool>, kSlots> g_slot_used{};
std::array<std::array<char, kPathBytes>, kSlots> g_slot_path{};

// The interrupt message, double-buffered: writers fill the idle buffer under a mutex, then
// publish its index.
std::mutex g_message_mutex;
std::array<std::array<char, 512>, 2> g_message{};
std::atomic<int> g_message_index{-1};

int register_temporary(const std::filesystem::path& temp) {
  const std::string text = temp.string();
  if (text.size() >= kPathBytes) return -1;
  for (int i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (g_slot_used[i].compare_exchange_strong(expected, true)) {
      std::memcpy(g_slot_path[i].data(), text.c_str(), text.size() + 1);
      return i;
    }
  }
  return -1;  // more than kSlots at once: that one is cleaned up by its destructor only
}

void unregister_temporary(int slot) {
  if (slot >= 0) g_slot_used[slot].store(false);
}

void write_all(int fd, const char* text) {
  std::size_t left = std::strlen(text);
  while (left > 0) {
    const ssize_t n = ::write(fd, text, left);
    if (n <= 0) return;
    text += n;
    left -= std::size_t(n);
  }
}

extern "C" void on_interrupt(int sig) {
  for (int i = 0; i < kSlots; ++i) {
    if (g_slot_used[i].load()) ::unlink(g_slot_path[i].data());
  }
  write_all(STDERR_FILENO, "\nglovebake: interrupted: ");
  const int index = g_message_index.load();
  write_all(STDERR_FILENO, index >= 0 ? g_message[index].data() : "no output was written");
  write_all(STDERR_FILENO, "; no partial file left\n");
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ec;
  if (std::filesystem::equivalent(a, b, ec)) return true;
  return std::filesystem::weakly_canonical(a, ec) == std::filesystem::weakly_canonical(b, ec) &&
         !ec;
}

}  // namespace

void check_output(const std::filesystem::path& out, std::span<const std::filesystem::path> inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(out, ec);
  if (fs::is_directory(status)) throw OutputError(out.string(), "is a folder, not a file");
  if (fs::exists(status) && !fs::is_regular_file(status))
    throw OutputError(out.string(), "is not a regular file (a device or a pipe): not replaced");
  const fs::path folder = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(folder, ec))
    throw OutputError(out.string(), "the folder " + folder.string() + " does not exist");
  for (const fs::path& input : inputs) {
    if (same_file(out, input))
      throw OutputError(out.string(), "is also an input of this command: not overwritten");
  }
}

AtomicFile::AtomicFile(std::filesystem::path path, bool binary) : path_(std::move(path)) {
  check_output(path_);
  temp_ = path_;
  temp_ += ".tmp-" + std::to_string(::getpid());
  slot_ = register_temporary(temp_);
  out_.open(temp_, binary ? std::ios::out | std::ios::binary | std::ios::trunc
                          : std::ios::out | std::ios::trunc);
  if (!out_) {
    const int error = errno;
    unregister_temporary(slot_);
    throw OutputError(path_.string(), std::string("cannot create: ") + std::strerror(error));
  }
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::error_code ignored;
  std::filesystem::remove(temp_, ignored);
  unregister_temporary(slot_);
}

void AtomicFile::commit() {
  out_.flush();
  if (!out_) throw OutputError(path_.string(), "write failed (disk full or file too large?)");
  out_.close();
  if (!out_) throw OutputError(path_.string(), "write failed (disk full or file too large?)");
  // fsync before rename: after a crash the file is either the old one or the whole new one.
  // A failing fsync means the data may not be on the disk: that is a write error too.
  const int fd = ::open(temp_.c_str(), O_RDONLY);
  if (fd < 0 || ::fsync(fd) != 0) {
    const int error = errno;
    if (fd >= 0) ::close(fd);
    if (error != EINVAL && error != EROFS)  // fsync unsupported on this file system
      throw OutputError(path_.string(), std::string("write failed: ") + std::strerror(error));
  } else {
    ::close(fd);
  }
  std::error_code error;
  std::filesystem::rename(temp_, path_, error);
  if (error) throw OutputError(path_.string(), "cannot rename temporary file: " + error.message());
  committed_ = true;
  unregister_temporary(slot_);
}

void remove_temporaries_on_interrupt() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction action {};
    action.sa_handler = on_interrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
    // A file-size limit (ulimit -f) makes write() fail with EFBIG instead of killing the
    // process, so the write error is reported and the temporary removed.
    ::signal(SIGXFSZ, SIG_IGN);
  });
}

void set_interrupt_message(const std::string& line) {
  std::lock_guard lock(g_message_mutex);
  const int next = g_message_index.load() == 0 ? 1 : 0;
  const std::size_t n = std::min(line.size(), g_message[next].size() - 1);
  std::memcpy(g_message[next].data(), line.data(), n);
  g_message[next][n] = '\0';
  g_message_index.store(next);
}

}  // namespace glovebake
