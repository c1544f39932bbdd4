// Files: URI references, folder containment and content hashes (xxHash); whole-file reads, UTF-8 path
// strings and atomic writes come from bake/runtime/file_io.h (included).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "bake/runtime/file_io.h"

namespace aobake {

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

// 128-bit XXH3 of the concatenated files' bytes (each preceded by its size), as 32 hex digits.
std::string hashFiles(const std::vector<std::filesystem::path>& files);
std::string hashBytes(const void* data, size_t size);

// hashFiles, fed with the files' bytes as a reader reads them: a loader hashes the very bytes it decoded
// (no second read, and no window in which the file can change between the two).
class FilesHasher {
 public:
  FilesHasher();
  ~FilesHasher();
  FilesHasher(const FilesHasher&) = delete;
  FilesHasher& operator=(const FilesHasher&) = delete;
  void addFile(const void* data, size_t size);  // one file's bytes, in the order of the file list
  std::string digest() const;                    // hashFiles of the files added so far

 private:
  void* state_;
};

}  // namespace aobake
