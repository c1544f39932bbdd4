// The command line's output: a message sink that prints whole lines under a lock (any thread), and a
// progress display that draws a bar a few times a second on a terminal and nothing otherwise.
#pragma once

#include <chrono>
#include <mutex>
#include <string>

#include "bake/runtime/progress.h"

namespace aobake::cli {

class Terminal {
 public:
  explicit Terminal(bool quiet);
  bool quiet() const { return quiet_; }
  bool interactive() const { return tty_; }
  void info(const std::string& line);   // stderr unless quiet
  void warn(const std::string& line);   // stderr unless quiet
  void error(const std::string& line);  // stderr always
  // A progress callback for the library, labelled with `what` (e.g. the block name).
  ProgressFn progress(const std::string& what);
  void endProgress();

 private:
  void clearBar();
  bool quiet_, tty_;
  std::mutex mutex_;
  bool barShown_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace aobake::cli
