// Level layout files (DESIGN.md 4 and 8): which baked block goes where.
//   {"version": 1, "blocks": {"wall": "baked/wall.bake.json", ...},
//    "instances": [{"name": "w0", "block": "wall", "translation": [x,y,z], "rotation": [x,y,z,w],
//                   "scale": [x,y,z]}, {"block": "floor", "matrix": [16 numbers, column-major]}, ...]}
// Blocks are named by their NAME.bake.json, relative to the layout file. TRS members default to
// identity and compose as glTF nodes do (T * R * S); `matrix` excludes TRS. Instance names are unique; a
// missing name defaults to BLOCK-INDEX. Every error names the instance's index and name.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace aobake {

struct LayoutInstance {
  std::string name;
  std::string block;       // key into Layout::blocks
  int blockIndex = -1;     // index into Layout::blockNames
  glm::dmat4 transform{1.0};  // block space -> world, column-major
};

struct Layout {
  std::filesystem::path file;
  std::vector<std::string> blockNames;               // the blocks instances use, in first-use order
  std::map<std::string, std::filesystem::path> blocks;  // name -> NAME.bake.json (resolved against the layout's folder)
  std::vector<LayoutInstance> instances;
};

// Parses and validates (unknown block, non-finite or singular transform, duplicate names, TRS mixed
// with matrix, malformed members). Does not read the blocks. Throws InputError.
Layout readLayout(const std::filesystem::path& file);

// The same from the file's text (what readLayout calls after reading it; fuzzers and tests call it
// without a file). `file` names the layout in messages and is the folder block paths resolve against;
// it is not read. Only InputError escapes for bad input.
Layout parseLayout(const std::string& text, const std::filesystem::path& file);

// Throws InputError "WHERE: ..." unless m is affine (last row 0, 0, 0, 1), finite, within +-1e30 and
// not singular (|det| > 1e-12 of its largest column's length cubed): what an instance may be placed by.
void checkTransform(const glm::dmat4& m, const std::string& where);

// "instance 3 \"w0\"": how messages name an instance.
std::string describeInstance(size_t index, const std::string& name);

}  // namespace aobake
