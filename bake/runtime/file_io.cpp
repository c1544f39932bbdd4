#include "bake/runtime/file_io.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>
#include <regex>
#include <set>

#include "bake/runtime/errors.h"

namespace fs = std::filesystem;

namespace aobake {

namespace {
std::mutex gPendingMutex;
std::set<fs::path>& pending() {
  static std::set<fs::path> s;
  return s;
}
std::atomic<uint64_t> gCounter{0};
}  // namespace

std::vector<uint8_t> readFileBytes(const fs::path& p) {
  std::error_code ec;
  if (fs::is_directory(p, ec)) throw std::runtime_error(pathString(p) + " is a folder, not a file");
  std::ifstream f(p, std::ios::binary);
  if (!f) throw std::runtime_error("cannot open " + pathString(p) + ": " + std::strerror(errno));
  f.seekg(0, std::ios::end);
  std::streamoff size = f.tellg();
  if (size < 0) throw std::runtime_error("cannot read " + pathString(p));
  f.seekg(0);
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  if (size > 0 && !f.read(reinterpret_cast<char*>(bytes.data()), size))
    throw std::runtime_error("cannot read " + pathString(p));
  return bytes;
}

std::string pathString(const fs::path& p) {
  auto u8 = p.u8string();
  return std::string(u8.begin(), u8.end());
}

fs::path temporaryPathFor(const fs::path& target) {
  fs::path dir = target.parent_path();
  std::string name = "." + pathString(target.filename()) + ".tmp" + std::to_string(::getpid()) + "-" +
                     std::to_string(gCounter++);
  // Keep the real extension last so libraries that pick the format from the name still work.
  name += target.extension().string();
  return dir / fs::u8path(name);
}

void writeAtomically(const fs::path& target, const std::function<void(const fs::path&)>& write) {
  fs::path tmp = temporaryPathFor(target);
  {
    std::lock_guard<std::mutex> lock(gPendingMutex);
    pending().insert(tmp);
  }
  auto forget = [&] {
    std::lock_guard<std::mutex> lock(gPendingMutex);
    pending().erase(tmp);
  };
  try {
    write(tmp);
    int fd = ::open(tmp.c_str(), O_RDONLY);
    if (fd < 0) throw OutputError(pathString(target) + ": the temporary file was not written");
    ::fsync(fd);
    ::close(fd);
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) throw OutputError(pathString(target) + ": cannot rename the temporary file into place: " + ec.message());
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    forget();
    throw;
  }
  forget();
}

void writeBytesAtomically(const fs::path& target, const void* data, size_t size) {
  writeAtomically(target, [&](const fs::path& tmp) {
    std::ofstream f(tmp, std::ios::binary);
    f.write(static_cast<const char*>(data), std::streamsize(size));
    f.close();
    if (!f) throw OutputError(pathString(target) + ": write failed: " + std::strerror(errno));
  });
}

void writeTextAtomically(const fs::path& target, const std::string& text) {
  writeBytesAtomically(target, text.data(), text.size());
}

size_t removeStaleTemporaries(const fs::path& dir) {
  // Temporary names are ".NAME.tmpPID-COUNTER.EXT" (temporaryPathFor).
  static const std::regex pattern(R"(^\..+\.tmp([0-9]+)-[0-9]+(\.[^.]*)?$)");
  size_t removed = 0;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (!std::regex_match(name, m, pattern)) continue;
    const std::string digits = m[1].str();
    if (digits.size() > 9) continue;  // not a pid this machine makes (std::stol would throw)
    pid_t pid = pid_t(std::stol(digits));
    if (pid == ::getpid() || (::kill(pid, 0) == 0 || errno == EPERM)) continue;  // still running
    if (fs::remove(e.path(), ec)) ++removed;
  }
  return removed;
}

void removePendingTemporaries() {
  std::lock_guard<std::mutex> lock(gPendingMutex);
  for (const auto& p : pending()) ::unlink(p.c_str());
  pending().clear();
}

}  // namespace aobake
