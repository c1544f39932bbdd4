// See exr_deflate.h. zlib's contracts, kept here: compress2 writes a zlib stream of sourceLen bytes into
// dest, whose capacity *destLen is, and sets *destLen to its length (Z_OK), or returns Z_BUF_ERROR when
// it does not fit, Z_STREAM_ERROR for a level outside -1..9 and Z_MEM_ERROR without memory; compress is
// compress2 at the default level (6); uncompress inflates one zlib stream into dest (Z_OK with *destLen
// its length), Z_BUF_ERROR when dest is too small and Z_DATA_ERROR for bad data. libdeflate's
// compressors and decompressors are not shared between threads: each thread keeps its own.
#include "cli/exr_deflate.h"

#include <atomic>

#ifdef AOBAKE_WITH_LIBDEFLATE
#include <dlfcn.h>
#include <libdeflate.h>
#include <zlib.h>

namespace {

std::atomic<uint64_t> gCalls{0};

struct ThreadCoders {
  libdeflate_compressor* compressors[10] = {};
  libdeflate_decompressor* decompressor = nullptr;
  ThreadCoders() = default;
  ThreadCoders(const ThreadCoders&) = delete;
  ThreadCoders& operator=(const ThreadCoders&) = delete;
  ~ThreadCoders() {
    for (libdeflate_compressor* c : compressors)
      if (c) libdeflate_free_compressor(c);
    if (decompressor) libdeflate_free_decompressor(decompressor);
  }
  libdeflate_compressor* compressor(int level) {
    if (!compressors[level]) compressors[level] = libdeflate_alloc_compressor(level);
    return compressors[level];
  }
  libdeflate_decompressor* inflater() {
    if (!decompressor) decompressor = libdeflate_alloc_decompressor();
    return decompressor;
  }
};

ThreadCoders& threadCoders() {
  thread_local ThreadCoders coders;
  return coders;
}

}  // namespace

extern "C" {

int compress2(Bytef* dest, uLongf* destLen, const Bytef* source, uLong sourceLen, int level) {
  if (level == Z_DEFAULT_COMPRESSION) level = 6;
  if (level < 0 || level > 9) return Z_STREAM_ERROR;
  gCalls.fetch_add(1, std::memory_order_relaxed);
  ThreadCoders& coders = threadCoders();
  libdeflate_compressor* c = coders.compressor(level);
  if (!c) return Z_MEM_ERROR;
  size_t n = libdeflate_zlib_compress(c, source, sourceLen, dest, *destLen);
  if (n == 0 && level != 0) {
    // Did not fit: stored blocks, whose few bytes per 64 KiB zlib's compressBound allows for.
    libdeflate_compressor* stored = coders.compressor(0);
    if (!stored) return Z_MEM_ERROR;
    n = libdeflate_zlib_compress(stored, source, sourceLen, dest, *destLen);
  }
  if (n == 0) return Z_BUF_ERROR;
  *destLen = uLongf(n);
  return Z_OK;
}

int compress(Bytef* dest, uLongf* destLen, const Bytef* source, uLong sourceLen) {
  return compress2(dest, destLen, source, sourceLen, Z_DEFAULT_COMPRESSION);
}

int uncompress(Bytef* dest, uLongf* destLen, const Bytef* source, uLong sourceLen) {
  gCalls.fetch_add(1, std::memory_order_relaxed);
  libdeflate_decompressor* d = threadCoders().inflater();
  if (!d) return Z_MEM_ERROR;
  size_t out = 0;
  switch (libdeflate_zlib_decompress(d, source, sourceLen, dest, *destLen, &out)) {
    case LIBDEFLATE_SUCCESS: *destLen = uLongf(out); return Z_OK;
    case LIBDEFLATE_INSUFFICIENT_SPACE: return Z_BUF_ERROR;
    default: return Z_DATA_ERROR;
  }
}

}  // extern "C"

namespace aobake::cli {

std::string exrDeflateDescription() {
  // The process's compress2 (what OpenEXR's unversioned reference binds to) is this file's only when the
  // executable exports it.
  if (dlsym(RTLD_DEFAULT, "compress2") != reinterpret_cast<void*>(&compress2))
    return "zlib (libdeflate " LIBDEFLATE_VERSION_STRING " linked, but the process's compress2 is zlib's)";
  return "libdeflate " LIBDEFLATE_VERSION_STRING;
}

uint64_t exrDeflateCalls() { return gCalls.load(std::memory_order_relaxed); }

}  // namespace aobake::cli

#else

namespace aobake::cli {

std::string exrDeflateDescription() { return "zlib (built without libdeflate)"; }
uint64_t exrDeflateCalls() { return 0; }

}  // namespace aobake::cli

#endif
