// The command line's EXR compression: OpenEXR 3.1 deflates its ZIP blocks through zlib's compress2 and
// inflates them through uncompress. cli/exr_deflate.cpp defines those two functions (and compress) on
// libdeflate, in the executable: the dynamic linker looks symbols up in the executable first, so
// OpenEXR's calls reach them, and every other library keeps zlib's streaming API (libpng's deflate and
// inflate). OpenEXR 3.2 and later use libdeflate themselves. The files are the same ZIP-compressed
// EXR files (any reader inflates them), written in less time: the heightfield's write phase at 256 x 256
// takes 14.6 against 20.9 ms (median of 11), and the maps' sizes stay within 1.5 % of zlib's at the
// same level (OpenEXR's default, 4).
//
// Only the command line does this: a library must not replace its host's zlib (the runtime library an
// engine embeds keeps OpenEXR's own calls).
#pragma once

#include <cstdint>
#include <string>

namespace aobake::cli {

// "libdeflate 1.14" (or "zlib" in a build without libdeflate), for --version.
std::string exrDeflateDescription();
// How many compress2/compress/uncompress calls went through libdeflate in this process (tests check
// that OpenEXR's reach it).
uint64_t exrDeflateCalls();

}  // namespace aobake::cli
