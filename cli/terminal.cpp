#include "cli/terminal.h"

#include <unistd.h>

#include <cstdio>

namespace aobake::cli {

Terminal::Terminal(bool quiet) : quiet_(quiet), tty_(::isatty(2) != 0) {}

void Terminal::clearBar() {
  if (barShown_) {
    std::fputs("\r\033[K", stderr);
    barShown_ = false;
  }
}

void Terminal::info(const std::string& line) {
  if (quiet_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  clearBar();
  std::fprintf(stderr, "%s\n", line.c_str());
}

void Terminal::warn(const std::string& line) { info(line); }

void Terminal::error(const std::string& line) {
  std::lock_guard<std::mutex> lock(mutex_);
  clearBar();
  std::fprintf(stderr, "aobake: error: %s\n", line.c_str());
}

ProgressFn Terminal::progress(const std::string& what) {
  if (quiet_ || !tty_) return {};
  return [this, what](const std::string& phase, double f) {
    auto now = std::chrono::steady_clock::now();
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return true;
    if (now - last_ < std::chrono::milliseconds(200) && f < 1.0) return true;
    last_ = now;
    const int width = 30;
    int filled = int(f * width + 0.5);
    std::string bar(size_t(filled), '#');
    bar += std::string(size_t(width - filled), '.');
    std::fprintf(stderr, "\r\033[K%s [%s] %3d%% %s", what.c_str(), bar.c_str(), int(f * 100 + 0.5), phase.c_str());
    std::fflush(stderr);
    barShown_ = true;
    return true;
  };
}

void Terminal::endProgress() {
  std::lock_guard<std::mutex> lock(mutex_);
  clearBar();
}

}  // namespace aobake::cli
