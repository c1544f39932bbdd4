#include "bake/runtime/layout.h"

#include <cmath>
#include <cstring>
#include <set>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>

#include "bake/runtime/errors.h"
#include "bake/runtime/json_file.h"
#include "bake/runtime/file_io.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace aobake {

void checkTransform(const glm::dmat4& m, const std::string& where) {
  if (m[0][3] != 0 || m[1][3] != 0 || m[2][3] != 0 || m[3][3] != 1)
    throw InputError(where + ": the transform must be affine (its last row 0, 0, 0, 1)");
  // World positions are traced and stored in float: a transform beyond +-1e30 would overflow them.
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r]) || std::fabs(m[c][r]) > 1e30) throw InputError(where + ": the transform is not finite (or beyond 1e30)");
  double det = glm::determinant(glm::dmat3(m));
  double scale = 0;
  for (int c = 0; c < 3; ++c) scale = std::max(scale, glm::length(glm::dvec3(m[c])));
  if (!std::isfinite(det) || !(std::fabs(det) > 1e-12 * scale * scale * scale) || scale == 0)
    throw InputError(where + ": the transform is singular (determinant " + std::to_string(det) + ")");
}

std::string describeInstance(size_t index, const std::string& name) {
  return "instance " + std::to_string(index) + (name.empty() ? "" : " \"" + name + "\"");
}

namespace {

std::vector<double> numbers(const json& v, size_t count, const std::string& where, const char* member) {
  if (!v.is_array() || v.size() != count)
    throw InputError(where + ": \"" + member + "\" must be an array of " + std::to_string(count) + " numbers");
  std::vector<double> out;
  for (const auto& x : v) {
    if (!x.is_number()) throw InputError(where + ": \"" + member + "\" must hold numbers only");
    double d = x.get<double>();
    if (!std::isfinite(d)) throw InputError(where + ": \"" + member + "\" holds a non-finite number");
    out.push_back(d);
  }
  return out;
}

}  // namespace

Layout readLayout(const fs::path& file) {
  std::vector<uint8_t> bytes;
  try {
    bytes = readFileBytes(file);
  } catch (const std::exception& e) {
    throw InputError(pathString(file) + ": cannot read: " + e.what());
  }
  return parseLayout(std::string(bytes.begin(), bytes.end()), file);
}

Layout parseLayout(const std::string& text, const fs::path& file) {
  const std::string fname = pathString(file);
  // A layout nests four levels; parseJsonText's limit (64) keeps it away from a million nested brackets.
  const json j = parseJsonText(text, fname);
  if (!j.is_object()) throw InputError(fname + ": a layout must be a JSON object");
  // Compared as a 64-bit integer: get<int>() would truncate 4294967297 to 1.
  if (j.contains("version") && (!j["version"].is_number_integer() || j["version"].get<int64_t>() != 1))
    throw InputError(fname + ": unsupported layout version " + j["version"].dump() + " (expected 1)");
  if (!j.contains("blocks") || !j["blocks"].is_object()) throw InputError(fname + ": \"blocks\" (an object) missing");
  if (!j.contains("instances") || !j["instances"].is_array()) throw InputError(fname + ": \"instances\" (an array) missing");
  Layout L;
  L.file = file;
  const fs::path dir = file.parent_path();
  for (const auto& [name, path] : j["blocks"].items()) {
    if (!path.is_string() || path.get<std::string>().empty())
      throw InputError(fname + ": block \"" + name + "\" must name its NAME.bake.json as a string");
    L.blocks[name] = dir / fs::u8path(path.get<std::string>());
  }
  std::set<std::string> names;
  std::map<std::string, int> blockIndex;
  size_t index = 0;
  for (const auto& inst : j["instances"]) {
    std::string where = fname + ": " + describeInstance(index, inst.is_object() && inst.contains("name") && inst["name"].is_string()
                                                                   ? inst["name"].get<std::string>() : "");
    if (!inst.is_object()) throw InputError(where + ": must be an object");
    LayoutInstance li;
    if (!inst.contains("block") || !inst["block"].is_string()) throw InputError(where + ": \"block\" (a string) missing");
    li.block = inst["block"].get<std::string>();
    if (!L.blocks.count(li.block))
      throw InputError(where + ": unknown block \"" + li.block + "\" (not in \"blocks\")");
    if (inst.contains("name")) {
      if (!inst["name"].is_string() || inst["name"].get<std::string>().empty())
        throw InputError(where + ": \"name\" must be a non-empty string");
      li.name = inst["name"].get<std::string>();
    } else {
      li.name = li.block + "-" + std::to_string(index);
    }
    where = fname + ": " + describeInstance(index, li.name);
    if (!names.insert(li.name).second) throw InputError(where + ": the name is used by an earlier instance");
    const bool hasTrs = inst.contains("translation") || inst.contains("rotation") || inst.contains("scale");
    if (inst.contains("matrix")) {
      if (hasTrs) throw InputError(where + ": \"matrix\" excludes \"translation\", \"rotation\" and \"scale\"");
      std::vector<double> m = numbers(inst["matrix"], 16, where, "matrix");
      std::memcpy(glm::value_ptr(li.transform), m.data(), 16 * sizeof(double));
      if (m[3] != 0 || m[7] != 0 || m[11] != 0 || m[15] != 1)
        throw InputError(where + ": \"matrix\" must be affine (its last row 0, 0, 0, 1; column-major)");
    } else {
      glm::dmat4 T(1.0), R(1.0), S(1.0);
      if (inst.contains("translation")) {
        auto t = numbers(inst["translation"], 3, where, "translation");
        T = glm::translate(glm::dmat4(1.0), glm::dvec3(t[0], t[1], t[2]));
      }
      if (inst.contains("rotation")) {
        auto r = numbers(inst["rotation"], 4, where, "rotation");
        glm::dquat q(r[3], r[0], r[1], r[2]);  // layout (as glTF): x, y, z, w
        double len = glm::length(q);
        // Hand-written and rounded layouts are rarely exactly unit: normalize, but refuse what is not a rotation.
        if (!(std::fabs(len - 1.0) < 1e-3))
          throw InputError(where + ": \"rotation\" is not a unit quaternion (length " + std::to_string(len) + ")");
        R = glm::mat4_cast(q / len);
      }
      if (inst.contains("scale")) {
        auto s = numbers(inst["scale"], 3, where, "scale");
        S = glm::scale(glm::dmat4(1.0), glm::dvec3(s[0], s[1], s[2]));
      }
      li.transform = T * R * S;
    }
    checkTransform(li.transform, where);
    auto [it, fresh] = blockIndex.try_emplace(li.block, int(L.blockNames.size()));
    if (fresh) L.blockNames.push_back(li.block);
    li.blockIndex = it->second;
    L.instances.push_back(std::move(li));
    ++index;
  }
  return L;
}

}  // namespace aobake
