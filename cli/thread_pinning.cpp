#include "cli/thread_pinning.h"

#include <pthread.h>
#include <sched.h>

#include <cstdlib>
#include <cstring>
#include <vector>

#include <tbb/task_arena.h>
#include <tbb/task_scheduler_observer.h>

namespace aobake::cli {
namespace {

// The CPUs of the process's affinity mask, in order, as they were before any thread was pinned (the
// mask read later is the calling thread's own).
const std::vector<int>& allowedCpus() {
  static const std::vector<int> cpus = [] {
    std::vector<int> v;
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0)
      for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &set)) v.push_back(c);
    return v;
  }();
  return cpus;
}

bool disabledByEnvironment() {
  const char* e = std::getenv("AOBAKE_PIN_THREADS");
  return e && std::strcmp(e, "0") == 0;
}

// Pins each thread that enters the default arena to the CPU of its slot: the main thread (slot 0) and the
// workers (1 .. n-1) each to their own.
class Pinning : public tbb::task_scheduler_observer {
 public:
  explicit Pinning(std::vector<int> cpus) : cpus_(std::move(cpus)) { observe(true); }
  void on_scheduler_entry(bool) override {
    const int slot = tbb::this_task_arena::current_thread_index();
    if (slot < 0) return;
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpus_[size_t(slot) % cpus_.size()], &set);
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);  // best effort: a refusal leaves the thread free
  }

 private:
  std::vector<int> cpus_;
};

// Made once and kept for the life of the process, never destroyed: TBB frees an observer's record only
// after every thread has left it, which at exit may be never (LeakSanitizer reported it once the
// observer was destroyed with the process's statics).
Pinning* gPinning = nullptr;

}  // namespace

bool pinThreadsToCpus(int threads) {
  if (gPinning || disabledByEnvironment()) return gPinning != nullptr;
  const std::vector<int>& cpus = allowedCpus();
  const int n = threads > 0 ? threads : tbb::this_task_arena::max_concurrency();
  if (cpus.size() < 2 || size_t(n) != cpus.size()) return false;
  gPinning = new Pinning(cpus);
  return true;
}

std::string threadPinningDescription() {
  if (disabledByEnvironment()) return "threads not pinned (AOBAKE_PIN_THREADS=0)";
  const size_t n = allowedCpus().size();
  if (n < 2) return "threads not pinned (one CPU)";
  return "threads pinned to CPUs when they use all " + std::to_string(n);
}

}  // namespace aobake::cli
