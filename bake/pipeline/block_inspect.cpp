// Block inspection: see block_inspect.h.
#include "bake/pipeline/block_inspect.h"

#include <string>
#include <vector>

#include "bake/pipeline/block_bake.h"
#include "bake/runtime/errors.h"
#include "bake/trace/texel_raster.h"
#include "bake/trace/uv_quality.h"
#include "formats/gltf_reader.h"

namespace aobake {

namespace {

nlohmann::json vec3Json(const glm::vec3& v) { return {v.x, v.y, v.z}; }

}  // namespace

nlohmann::json inspectBlock(const std::filesystem::path& file, const BlockInspectOptions& opt) {
  GltfLoadOptions lo;
  lo.uvSet = -1;
  lo.requireUv = false;
  lo.allowExternal = opt.allowExternal;
  lo.ignoreExtensions = opt.ignoreExtensions;
  const GltfLoadResult geo = loadGltf(file, lo);
  const BlockMesh& m = geo.mesh;

  nlohmann::json out;
  out["triangles"] = m.triangles.size();
  out["vertices"] = m.positions.size();
  const Box3 b = bounds(m);
  out["bounds"] = {{"min", vec3Json(b.lo)}, {"max", vec3Json(b.hi)}};
  out["size"] = vec3Json(b.size());
  std::vector<size_t> perSource(m.sources.size(), 0);
  for (uint32_t s : m.triSource) ++perSource[s];
  nlohmann::json prims = nlohmann::json::array();
  for (size_t s = 0; s < m.sources.size(); ++s) {
    const PrimitiveSource& p = m.sources[s];
    prims.push_back({{"node", p.node}, {"mesh", p.mesh}, {"meshName", p.meshName}, {"primitive", p.primitive},
                     {"material", p.material}, {"doubleSided", p.doubleSided}, {"triangles", perSource[s]}});
  }
  out["primitives"] = std::move(prims);
  out["placedMeshes"] = geo.nodeInstances;
  out["computedNormals"] = geo.computedNormals;
  out["degenerateTriangles"] = geo.degenerateTriangles;
  out["skippedPrimitives"] = geo.skippedPrimitives;
  out["warnings"] = geo.warnings;

  // UV sets: TEXCOORD_0, 1, ... (glTF numbers them without gaps); a set counts when every primitive has it.
  nlohmann::json sets = nlohmann::json::array();
  int firstUsable = -1;
  for (int set = 0; set < 8; ++set) {
    GltfLoadOptions uo = lo;
    uo.uvSet = set;
    const GltfLoadResult r = loadGltf(file, uo);
    if (!r.mesh.hasUv()) break;
    TexelRasterOptions ro;
    ro.width = ro.height = opt.resolution;
    const TexelMap texels = rasterizeTexels(r.mesh, ro);
    const UvQuality q = measureUvQuality(r.mesh, texels, set);
    const std::string reason = uvUnusableReason(q);
    if (reason.empty() && firstUsable < 0) firstUsable = set;
    nlohmann::json s = uvQualityJson(q);
    s["set"] = set, s["usable"] = reason.empty(), s["reason"] = reason;
    s["coveredTexels"] = q.coveredTexels, s["resolution"] = opt.resolution;
    sets.push_back(std::move(s));
  }
  const size_t setCount = sets.size();
  out["uvSets"] = std::move(sets);
  out["uvResolution"] = opt.resolution;
  if (firstUsable == 0) out["advice"] = "bakes as it is (TEXCOORD_0)";
  else if (firstUsable > 0) out["advice"] = "bake with --uv " + std::to_string(firstUsable) + " (TEXCOORD_0 is unusable)";
  else if (setCount == 0) out["advice"] = "has no UV set: bake with --unwrap";
  else out["advice"] = "no UV set can carry an AO map: bake with --unwrap";
  return out;
}

}  // namespace aobake
