// Progress reporting and cancellation for long library calls (xatlas style): the callback may be
// called from any thread, at most every few thousand work items; returning false cancels the call,
// which then throws InterruptedError. The process-wide interrupt flag is raised by the command line's
// SIGINT/SIGTERM handler and checked at the same places.
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include "bake/runtime/errors.h"

namespace aobake {

std::atomic<bool>& interruptFlag();

// phase: a short name ("texels", "rays", "grid"); fraction in [0,1].
using ProgressFn = std::function<bool(const std::string& phase, double fraction)>;

class ProgressTracker {
 public:
  ProgressTracker(const ProgressFn& fn, std::string phase, size_t total)
      : fn_(fn), phase_(std::move(phase)), total_(total ? total : 1) {}
  // Adds finished work items; throws InterruptedError when interrupted or cancelled.
  void add(size_t n) {
    size_t done = done_.fetch_add(n) + n;
    if (interruptFlag().load(std::memory_order_relaxed)) throw InterruptedError();
    if (fn_ && !fn_(phase_, double(done) / double(total_))) {
      interruptFlag() = true;
      throw InterruptedError();
    }
  }

 private:
  const ProgressFn& fn_;
  std::string phase_;
  size_t total_;
  std::atomic<size_t> done_{0};
};

}  // namespace aobake
