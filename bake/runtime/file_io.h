// Files: whole-file reads, UTF-8 path strings for messages, and atomic writes: every output is written
// to a temporary name in its folder and renamed over the target, so a failed or interrupted run never
// leaves a half-written file where a good one was. Part of the run-time library (no dependencies).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace aobake {

std::vector<uint8_t> readFileBytes(const std::filesystem::path& p);
std::string pathString(const std::filesystem::path& p);  // UTF-8

// The temporary name used for `target` (same folder, so the rename is atomic).
std::filesystem::path temporaryPathFor(const std::filesystem::path& target);

// Calls write(tmp) to produce the file at a temporary path, fsyncs it and renames it over target.
// On any failure the temporary file is removed and OutputError is thrown; target is untouched.
void writeAtomically(const std::filesystem::path& target,
                     const std::function<void(const std::filesystem::path& tmp)>& write);
void writeTextAtomically(const std::filesystem::path& target, const std::string& text);
void writeBytesAtomically(const std::filesystem::path& target, const void* data, size_t size);

// Temporary files still being written, removed by removePendingTemporaries() (from a signal handler's
// follow-up, or at exit after an interruption).
void removePendingTemporaries();

// Removes temporary files in `dir` left by aobake processes that no longer run (killed with SIGKILL or
// by a power cut mid-write); returns how many. Files of running processes are left alone.
size_t removeStaleTemporaries(const std::filesystem::path& dir);

}  // namespace aobake
