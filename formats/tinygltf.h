// tinygltf with the configuration aobake compiles it with (formats/tinygltf_impl.cpp): no image
// decoding (AO baking needs geometry only) and no loading of external images.
#pragma once
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_USE_CPP14
#include <tiny_gltf.h>

#include <filesystem>
#include <string>
#include <vector>

namespace aobake {

class FilesHasher;  // formats/file_util.h

// File-system callbacks for tinygltf (one set for every reader of glTF files): plain reads, with no
// shell expansion of paths (tinygltf's defaults expand `~` and `$VAR` with wordexp), no writes, and
// no reads outside baseDir unless allowExternal (a build machine bakes files it did not author); every
// file read is appended to `files` (and its bytes given to `hasher`) when given, a refused path is kept
// in `refused`.
struct TinygltfFiles {
  std::filesystem::path baseDir;
  bool allowExternal = false;
  std::vector<std::filesystem::path>* files = nullptr;
  FilesHasher* hasher = nullptr;  // gets the bytes of every file read (with files, in its order)
  std::string refused;
};
// The callbacks over ctx (which must outlive the load).
tinygltf::FsCallbacks tinygltfFsCallbacks(TinygltfFiles& ctx);
// Image "loader" that decodes nothing: aobake needs geometry, and copies images without decoding them.
bool tinygltfNoImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*);

}  // namespace aobake
