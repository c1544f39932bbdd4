#include "bake/runtime/baked_block.h"

#include <algorithm>
#include <cmath>

#include "bake/runtime/errors.h"
#include "bake/runtime/json_file.h"
#include "bake/runtime/exr_io.h"
#include "bake/runtime/file_io.h"
#include "bake/runtime/grid_file.h"

namespace fs = std::filesystem;

namespace aobake {

AoMap readAoMap(const fs::path& file) {
  ExrImage img = readExr(file);
  AoMap m;
  for (size_t c = 0; c < img.channels.size(); ++c)
    if (img.channels[c] == "Y") m.visibility = std::move(img.planes[c]);
  if (m.visibility.empty()) throw InputError(pathString(file) + ": not an AO map (no channel Y)");
  m.width = img.width, m.height = img.height;
  for (size_t t = 0; t < m.visibility.size(); ++t)
    if (!std::isfinite(m.visibility[t])) throw InputError(pathString(file) + ": texel " + std::to_string(t) + " is not finite");
  return m;
}

size_t bakedBlockBytes(const nlohmann::json& rep) {
  // A malformed report is refused later by readBakedBlock with a message; here it just estimates nothing.
  try {
    size_t res = rep.contains("texels") ? size_t(std::max(0, rep["texels"].value("resolution", 0))) : 0;
    size_t texels = res * res;
    size_t grid = 0;
    if (rep.contains("grid") && rep["grid"].contains("resolution")) {
      const auto& r = rep["grid"]["resolution"];
      grid = size_t(std::max(0, r.at(0).get<int>())) * size_t(std::max(0, r.at(1).get<int>())) *
             size_t(std::max(0, r.at(2).get<int>())) * (4 + 12) * 3;
    }
    return texels * (4 + 12 + 12 + 2) * 2 + grid;  // the arrays and the EXR planes they are read from
  } catch (const nlohmann::json::exception&) {
    return 0;
  }
}

BakedBlock readBakedBlock(const fs::path& report, bool needGrid, const std::string& name) {
  const std::string where = pathString(report);
  std::error_code ec;
  if (!fs::is_regular_file(report, ec)) throw InputError(where + ": baked block not found (bake it with aobake bake)");
  BakedBlock b;
  b.report = report;
  b.json = readJsonFile(report);
  const auto& j = b.json;
  const fs::path dir = report.parent_path();
  try {
    b.name = name.empty() ? j.at("block").get<std::string>() : name;
    b.uvSet = j.at("uvSet").get<int>();
    b.input = dir / fs::u8path(j.at("input").get<std::string>());
    b.distance = distanceFromJson(j.at("parameters").at("distance"), where);
    const auto& out = j.at("outputs");
    b.aoExr = dir / fs::u8path(out.at("ao").get<std::string>());
    b.aoPng = dir / fs::u8path(out.at("aoPng").get<std::string>());
    fs::path pos = dir / fs::u8path(out.at("position").get<std::string>());
    fs::path nrm = dir / fs::u8path(out.at("normal").get<std::string>());
    b.hasGrid = out.contains("grid");
    if (needGrid && !b.hasGrid)
      throw InputError(where + ": the block was baked without a grid (--no-grid); the assembly needs every block's grid");
    AoMap ao = readAoMap(b.aoExr);
    ExrImage p = readExr(pos), n = readExr(nrm);
    b.width = ao.width, b.height = ao.height;
    for (const ExrImage* img : {&p, &n})
      if (img->width != b.width || img->height != b.height)
        throw InputError(where + ": its maps have different sizes");
    const auto *pr = p.plane("R"), *pg = p.plane("G"), *pb = p.plane("B"), *pa = p.plane("A");
    const auto *nr = n.plane("R"), *ng = n.plane("G"), *nb = n.plane("B");
    if (!pr || !pg || !pb || !pa || !nr || !ng || !nb)
      throw InputError(where + ": a position or normal map lacks its channels (R, G, B, A)");
    const size_t N = size_t(b.width) * b.height;
    b.visibility = std::move(ao.visibility);
    b.position.resize(N), b.normal.resize(N), b.covered.resize(N), b.surface.resize(N);
    for (size_t i = 0; i < N; ++i) {
      b.position[i] = glm::vec3((*pr)[i], (*pg)[i], (*pb)[i]);
      b.normal[i] = glm::vec3((*nr)[i], (*ng)[i], (*nb)[i]);
      b.covered[i] = (*pa)[i] > 0.5f;
      // Gutter texels carry their nearest covered texel's unit normal; background texels hold 0.
      b.surface[i] = b.covered[i] || glm::dot(b.normal[i], b.normal[i]) > 0.25f;
      if (!std::isfinite(b.visibility[i]) || b.visibility[i] < 0 || b.visibility[i] > 1)
        throw InputError(pathString(b.aoExr) + ": texel " + std::to_string(i) + " holds V outside [0, 1]");
    }
    if (b.hasGrid) {
      b.grid = readGridFile(dir / fs::u8path(out.at("grid").get<std::string>())).grid;
      if (b.grid.distance != b.distance && !(std::isinf(b.grid.distance) && std::isinf(b.distance)))
        throw InputError(where + ": its grid was baked with another distance than its maps");
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + ": not a valid NAME.bake.json (" + e.what() + ")");
  }
  return b;
}

void requireSameDistance(const BakedBlock& first, const BakedBlock& other, const std::string& where) {
  if (other.distance == first.distance) return;
  auto dist = [](float d) { return std::isinf(d) ? std::string("inf") : std::to_string(d); };
  throw InputError(where + ": baked with --distance " + dist(other.distance) + " but block \"" + first.name + "\" with " +
                   dist(first.distance) + "; bake all blocks of a level with the same distance");
}

}  // namespace aobake
