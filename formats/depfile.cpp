// Dependency files: see depfile.h.
#include "formats/depfile.h"

#include <set>

#include "bake/runtime/file_io.h"

namespace fs = std::filesystem;

namespace aobake {
namespace {

std::string escaped(const fs::path& p) {
  std::string out;
  for (char c : p.lexically_normal().generic_u8string()) {
    if (c == ' ' || c == '#') out += '\\';
    if (c == '$') out += '$';
    out += c;
  }
  return out;
}

}  // namespace

std::string depfileText(const std::vector<DepfileRule>& rules) {
  std::string s;
  for (const auto& [target, inputs] : rules) {
    s += escaped(target) + ":";
    std::set<std::string> seen;
    for (const fs::path& in : inputs) {
      const std::string e = escaped(in);
      if (seen.insert(e).second) s += " \\\n  " + e;
    }
    s += "\n";
  }
  return s;
}

void writeDepfile(const fs::path& file, const std::vector<DepfileRule>& rules) {
  std::error_code ec;
  if (file.has_parent_path()) fs::create_directories(file.parent_path(), ec);
  writeTextAtomically(file, depfileText(rules));
}

void touchFiles(const std::vector<fs::path>& files) {
  const auto now = fs::file_time_type::clock::now();
  for (const fs::path& f : files) {
    std::error_code ec;
    fs::last_write_time(f, now, ec);
  }
}

}  // namespace aobake
