// The one translation unit that compiles tinygltf's implementation.
#define TINYGLTF_IMPLEMENTATION
#include "formats/tinygltf.h"

#include "bake/runtime/file_io.h"
#include "formats/file_util.h"

namespace fs = std::filesystem;

namespace aobake {
namespace {

bool fsFileExists(const std::string& path, void* user) {
  auto* ctx = static_cast<TinygltfFiles*>(user);
  const fs::path p = fs::u8path(path);
  if (!ctx->allowExternal && !isInsideFolder(ctx->baseDir, p)) {
    ctx->refused = path;
    return false;
  }
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

std::string fsExpand(const std::string& path, void*) { return path; }

bool fsRead(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  auto* ctx = static_cast<TinygltfFiles*>(user);
  const fs::path p = fs::u8path(path);
  if (!ctx->allowExternal && !isInsideFolder(ctx->baseDir, p)) {
    if (err) *err = "refused: outside the asset's folder (use --allow-external)";
    return false;
  }
  try {
    *out = readFileBytes(p);
  } catch (const std::exception& e) {
    if (err) *err = e.what();
    return false;
  }
  if (ctx->files) ctx->files->push_back(p);
  if (ctx->hasher) ctx->hasher->addFile(out->data(), out->size());
  return true;
}

bool fsWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "writing is not supported here";
  return false;
}

}  // namespace

tinygltf::FsCallbacks tinygltfFsCallbacks(TinygltfFiles& ctx) {
  return tinygltf::FsCallbacks{&fsFileExists, &fsExpand, &fsRead, &fsWrite, &ctx};
}

bool tinygltfNoImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

}  // namespace aobake
