#pragma once
// One status line on a terminal, rewritten in place; nothing when stderr is not a TTY, so logs
// and pipes get only the commands' own lines.

#include <unistd.h>

#include <iostream>
#include <string>

namespace glovebake::cli {

class StatusLine {
 public:
  StatusLine() : tty_(::isatty(STDERR_FILENO) != 0) {}
  ~StatusLine() { clear(); }
  StatusLine(const StatusLine&) = delete;
  StatusLine& operator=(const StatusLine&) = delete;

  bool on_terminal() const { return tty_; }
  void show(const std::string& text) {
    if (!tty_) return;
    std::cerr << "\r\033[K" << text << std::flush;
    shown_ = true;
  }
  void clear() {
    if (shown_) std::cerr << "\r\033[K" << std::flush;
    shown_ = false;
  }

 private:
  bool tty_;
  bool shown_ = false;
};

/// "[#########.....] 3/10"
inline std::string progress_bar(std::size_t done, std::size_t total, int width = 30) {
  const int filled = total ? int(std::size_t(width) * done / total) : width;
  return "[" + std::string(std::size_t(filled), '#') +
         std::string(std::size_t(width - filled), '.') + "] " + std::to_string(done) + "/" +
         std::to_string(total);
}

}  // namespace glovebake::cli
