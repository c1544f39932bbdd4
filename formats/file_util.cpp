#include "formats/file_util.h"


#include <cstdio>
#include <cstring>
#include <new>

#include <xxhash.h>

#include "bake/runtime/errors.h"

namespace fs = std::filesystem;

namespace aobake {

namespace {
std::string hex128(XXH128_hash_t h) {
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", (unsigned long long)h.high64, (unsigned long long)h.low64);
  return buf;
}
}  // namespace

std::string percentDecode(const std::string& s) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && hex(s[i + 1]) >= 0 && hex(s[i + 2]) >= 0) {
      out += char(hex(s[i + 1]) * 16 + hex(s[i + 2]));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string fileUriReference(const fs::path& relative) {
  static const char* hex = "0123456789ABCDEF";
  std::u8string u = relative.generic_u8string();
  std::string out;
  for (char8_t ch : u) {
    unsigned char c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) && c < 0x80) out += char(c);
    else if (c == '-' || c == '.' || c == '_' || c == '~' || c == '/') out += char(c);
    else out += '%', out += hex[c >> 4], out += hex[c & 15];
  }
  return out;
}

bool isInsideFolder(const fs::path& dir, const fs::path& p) {
  std::error_code ea, eb;
  const fs::path a = fs::weakly_canonical(dir.empty() ? fs::path(".") : dir, ea);
  const fs::path b = fs::weakly_canonical(p, eb);
  if (ea || eb) return false;  // unresolvable: not known to be inside
  auto ai = a.begin(), bi = b.begin();
  for (; ai != a.end(); ++ai, ++bi) {
    if (ai->empty()) continue;  // a trailing separator
    if (bi == b.end() || *ai != *bi) return false;
  }
  return true;
}

std::string hashBytes(const void* data, size_t size) { return hex128(XXH3_128bits(data, size)); }

FilesHasher::FilesHasher() : state_(XXH3_createState()) {
  if (!state_) throw std::bad_alloc();
  XXH3_128bits_reset(static_cast<XXH3_state_t*>(state_));
}

FilesHasher::~FilesHasher() { XXH3_freeState(static_cast<XXH3_state_t*>(state_)); }

void FilesHasher::addFile(const void* data, size_t size) {
  auto* st = static_cast<XXH3_state_t*>(state_);
  const uint64_t n = size;
  XXH3_128bits_update(st, &n, sizeof n);
  XXH3_128bits_update(st, data, size);
}

std::string FilesHasher::digest() const { return hex128(XXH3_128bits_digest(static_cast<XXH3_state_t*>(state_))); }

std::string hashFiles(const std::vector<fs::path>& files) {
  FilesHasher h;
  for (const auto& f : files) {
    const std::vector<uint8_t> b = readFileBytes(f);
    h.addFile(b.data(), b.size());
  }
  return h.digest();
}

}  // namespace aobake
