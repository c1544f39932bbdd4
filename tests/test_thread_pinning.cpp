// The command line's thread pinning (cli/thread_pinning.h): one CPU per TBB thread when the threads use
// every CPU of the affinity mask, nothing otherwise. ctest runs each test in its own process; run together,
// the one that pins comes last.
#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "cli/thread_pinning.h"

using namespace aobake::cli;

namespace {

std::vector<int> cpusOf(const cpu_set_t& set) {
  std::vector<int> cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  return cpus;
}

std::vector<int> processCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  EXPECT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  return cpusOf(set);
}

// Each arena slot that ran a task of a loop, with the CPUs its thread may run on. Every task waits (up to
// 5 s) until `threads` have started one, so that each thread takes part.
std::map<int, std::vector<int>> slotsAndCpus(int threads) {
  std::mutex m;
  std::map<int, std::vector<int>> seen;
  std::atomic<int> started{0};
  tbb::parallel_for(0, threads, 1, [&](int) {
    ++started;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (started < threads && std::chrono::steady_clock::now() < until) std::this_thread::yield();
    cpu_set_t set;
    CPU_ZERO(&set);
    pthread_getaffinity_np(pthread_self(), sizeof set, &set);
    std::lock_guard<std::mutex> lock(m);
    seen[tbb::this_task_arena::current_thread_index()] = cpusOf(set);
  });
  return seen;
}

}  // namespace

TEST(ThreadPinning, FewerThreadsThanCpusPinNothing) {
  unsetenv("AOBAKE_PIN_THREADS");
  const std::vector<int> cpus = processCpus();
  if (cpus.size() < 2) GTEST_SKIP() << "one CPU";
  EXPECT_FALSE(pinThreadsToCpus(int(cpus.size()) - 1));
  for (const auto& [slot, allowed] : slotsAndCpus(int(cpus.size()))) EXPECT_EQ(allowed, cpus) << "slot " << slot;
}

TEST(ThreadPinning, TheEnvironmentTurnsItOff) {
  setenv("AOBAKE_PIN_THREADS", "0", 1);
  const std::vector<int> cpus = processCpus();
  EXPECT_FALSE(pinThreadsToCpus(0));
  for (const auto& [slot, allowed] : slotsAndCpus(int(cpus.size()))) EXPECT_EQ(allowed, cpus) << "slot " << slot;
  EXPECT_EQ(threadPinningDescription(), "threads not pinned (AOBAKE_PIN_THREADS=0)");
}

TEST(ThreadPinning, EachThreadGetsItsOwnCpuWhenTheyUseThemAll) {
  unsetenv("AOBAKE_PIN_THREADS");
  const std::vector<int> cpus = processCpus();
  if (cpus.size() < 2) GTEST_SKIP() << "one CPU: nothing is pinned";
  ASSERT_EQ(size_t(tbb::this_task_arena::max_concurrency()), cpus.size());
  ASSERT_TRUE(pinThreadsToCpus(0));
  const auto seen = slotsAndCpus(int(cpus.size()));
  EXPECT_EQ(seen.size(), cpus.size());
  for (const auto& [slot, allowed] : seen) {
    ASSERT_GE(slot, 0);
    ASSERT_LT(size_t(slot), cpus.size());
    EXPECT_EQ(allowed, std::vector<int>{cpus[size_t(slot)]}) << "slot " << slot;
  }
  EXPECT_NE(threadPinningDescription().find("pinned to CPUs when they use all " + std::to_string(cpus.size())),
            std::string::npos);
}
