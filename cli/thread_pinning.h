// The command line's threads, one per CPU. When a command's TBB threads are as many as the CPUs the process
// may run on (--threads 0, the default, or that number), each is pinned to its own CPU of the process's
// affinity mask. The bakes alternate short serial steps with parallel ones (raster, BVH build, writes, and
// the trace); a worker woken for the next parallel step is otherwise often placed on the waking thread's
// CPU and the step starts on one core (docs/evaluation.md, section 1, measures the difference). Several such processes
// at once each put one thread on every CPU, as the kernel would; with fewer threads than CPUs nothing is
// pinned, so that processes sharing a machine by --threads keep their freedom to move.
// AOBAKE_PIN_THREADS=0 in the environment turns it off.
#pragma once

#include <string>

namespace aobake::cli {

// Starts pinning for the rest of the process when `threads` (0 = TBB's default) is the number of CPUs in
// the affinity mask and more than one; returns whether it did.
bool pinThreadsToCpus(int threads);

// For --version: "threads pinned to CPUs when they use all N" or why not.
std::string threadPinningDescription();

}  // namespace aobake::cli
