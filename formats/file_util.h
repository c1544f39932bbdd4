// Files: whole-file reads, UTF-8 path strings for messages, content hashes (xxHash), and atomic
// writes: every output is written to a temporary name in its folder and renamed over the target, so a
// failed or interrupted run never leaves a half-written file where a good one was.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace aobake {

std::vector<uint8_t> readFileBytes(const std::filesystem::path& p);
std::string pathString(const std::filesystem::path& p);  // UTF-8

// URI references to files (RFC 3986), as glTF's uri members hold them.
// A relative file path as a URI reference: '/' separators, every byte outside the unreserved set
// (ALPHA DIGIT - . _ ~) percent-encoded as UTF-8 ("maps/säule 1.png" -> "maps/s%C3%A4ule%201.png").
std::string fileUriReference(const std::filesystem::path& relative);
// The bytes a URI's %XX escapes stand for (invalid escapes are kept as they are).
std::string percentDecode(const std::string& s);

// Whether `p` names `dir` or something below it, after resolving "." , ".." and symbolic links of the
// parts that exist (how glTF readers and writers keep URIs inside the input folder). An empty `dir` is
// the working folder; a path that cannot be resolved is not inside.
bool isInsideFolder(const std::filesystem::path& dir, const std::filesystem::path& p);

// 128-bit XXH3 of the concatenated files' bytes, as 32 hex digits.
std::string hashFiles(const std::vector<std::filesystem::path>& files);
std::string hashBytes(const void* data, size_t size);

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
