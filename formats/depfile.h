// Dependency files in Makefile syntax, as compilers write them with -MD -MF: "TARGET: DEP DEP ...", one
// rule per output, for Ninja (`deps = gcc`), Make and CMake's DEPFILE to rebuild exactly what changed.
// Paths are written as given ('/' separators); spaces and '#' are escaped with a backslash, '$' as "$$".
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace aobake {

using DepfileRule = std::pair<std::filesystem::path, std::vector<std::filesystem::path>>;  // target, its inputs

// The rules as text (each input once per rule, in the order given).
std::string depfileText(const std::vector<DepfileRule>& rules);

// Writes the rules to `file` atomically. Throws OutputError.
void writeDepfile(const std::filesystem::path& file, const std::vector<DepfileRule>& rules);

// Sets the modification time of these existing files to now: an up-to-date job run by a build system
// marks its outputs as newer than the inputs that were touched without changing (Ninja and Make
// compare times; the content hash said nothing changed).
void touchFiles(const std::vector<std::filesystem::path>& files);

}  // namespace aobake
