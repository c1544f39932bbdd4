#include "bake/runtime/grid_file.h"

#include <algorithm>
#include <cmath>

#include "bake/runtime/errors.h"
#include "bake/runtime/file_io.h"

namespace fs = std::filesystem;

namespace aobake {

void writeGridFile(const fs::path& target, const AoGrid& g, const std::vector<ExrAttribute>& extra) {
  ExrImage img;
  img.width = g.res.x * g.res.z;
  img.height = g.res.y;
  const size_t n = size_t(img.width) * img.height;
  img.channels = {"A"};
  if (g.hasDirection) img.channels.insert(img.channels.end(), {"X", "Y", "Z"});
  img.planes.assign(img.channels.size(), std::vector<float>(n, 0.0f));
  for (int k = 0; k < g.res.z; ++k)
    for (int j = 0; j < g.res.y; ++j)
      for (int i = 0; i < g.res.x; ++i) {
        size_t px = size_t(j) * img.width + size_t(i) + size_t(k) * g.res.x;
        size_t gi = g.index(i, j, k);
        img.planes[0][px] = g.A[gi];
        if (g.hasDirection)
          for (int c = 0; c < 3; ++c) img.planes[1 + c][px] = g.d[gi][c];
      }
  img.attributes = extra;
  img.set("aobake:resolution", g.res);
  img.set("aobake:bounds", g.bounds);
  img.set("aobake:boundsMin", g.bounds.lo);
  img.set("aobake:boundsMax", g.bounds.hi);
  img.set("aobake:distance", g.distance);
  img.set("aobake:Am", g.Am);
  img.set("aobake:raysPerPoint", g.raysPerPoint);
  img.set("aobake:modelToGrid", glm::mat4(g.modelToGrid()));
  img.set("aobake:content", std::string("AO grid: A = occluded fraction of the full sphere within aobake:distance; "
                                        "X,Y,Z = average occluded direction (block space); pixel (i + k*nx, j) = grid point (i,j,k)"));
  writeExr(target, img);
}

namespace {

// A typed header attribute of a grid file; InputError naming the attribute when it is missing or has
// another type.
template <class T>
const T& gridAttribute(const ExrImage& img, const std::string& name, const char* key, const char* type) {
  const ExrAttribute* a = img.attribute(key);
  if (!a) throw InputError(name + ": not an aobake grid: header attribute " + key + " missing");
  if (const T* v = std::get_if<T>(&a->value)) return *v;
  throw InputError(name + ": header attribute " + key + " has the wrong type (expected " + type + ")");
}

}  // namespace

GridFile readGridFile(const fs::path& file) { return gridFromExr(readExr(file), pathString(file)); }

GridFile gridFromExr(const ExrImage& img, const std::string& name) {
  GridFile out;
  AoGrid& g = out.grid;
  g.res = gridAttribute<glm::ivec3>(img, name, "aobake:resolution", "v3i");
  g.bounds = gridAttribute<Box3>(img, name, "aobake:bounds", "box3f");
  g.distance = gridAttribute<float>(img, name, "aobake:distance", "float");
  g.Am = gridAttribute<float>(img, name, "aobake:Am", "float");
  g.raysPerPoint = gridAttribute<int>(img, name, "aobake:raysPerPoint", "int");
  if (g.res.x < 1 || g.res.y < 1 || g.res.z < 1 || g.res.x > 4096 || g.res.y > 4096 || g.res.z > 4096)
    throw InputError(name + ": aobake:resolution (" + std::to_string(g.res.x) + ", " + std::to_string(g.res.y) + ", " +
                     std::to_string(g.res.z) + ") is out of range");
  if (size_t(img.width) != size_t(g.res.x) * size_t(g.res.z) || img.height != g.res.y)
    throw InputError(name + ": image is " + std::to_string(img.width) + " x " + std::to_string(img.height) +
                     " but aobake:resolution needs " + std::to_string(g.res.x * g.res.z) + " x " + std::to_string(g.res.y));
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(g.bounds.lo[a]) || !std::isfinite(g.bounds.hi[a]) || !(g.bounds.hi[a] >= g.bounds.lo[a]))
      throw InputError(name + ": aobake:bounds is empty or not finite");
  if (!(g.distance > 0)) throw InputError(name + ": aobake:distance must be > 0");
  if (!std::isfinite(g.Am) || g.Am < 0 || g.Am >= 1) throw InputError(name + ": aobake:Am must be in [0, 1)");
  if (g.raysPerPoint < 0) throw InputError(name + ": aobake:raysPerPoint must be >= 0");
  const std::vector<float>* A = img.plane("A");
  if (!A) throw InputError(name + ": channel A missing");
  const std::vector<float>* X = img.plane("X");
  const std::vector<float>* Y = img.plane("Y");
  const std::vector<float>* Z = img.plane("Z");
  g.hasDirection = X && Y && Z;
  if (!g.hasDirection && (X || Y || Z)) throw InputError(name + ": channels X, Y, Z must come together");
  // An image handed in by a caller (not read by readExr) may have planes of another size.
  for (const char* c : {"A", "X", "Y", "Z"})
    if (const std::vector<float>* p = img.plane(c); p && p->size() != size_t(img.width) * size_t(img.height))
      throw InputError(name + ": channel " + c + " has " + std::to_string(p->size()) + " values, not one per pixel");
  const size_t n = g.points();
  g.A.assign(n, 0.0f);
  if (g.hasDirection) g.d.assign(n, glm::vec3(0.0f));
  for (int k = 0; k < g.res.z; ++k)
    for (int j = 0; j < g.res.y; ++j)
      for (int i = 0; i < g.res.x; ++i) {
        size_t px = size_t(j) * img.width + size_t(i) + size_t(k) * g.res.x;
        size_t gi = g.index(i, j, k);
        float a = (*A)[px];
        if (!std::isfinite(a) || a < -1e-6f || a > 1.0f + 1e-6f)
          throw InputError(name + ": A at grid point (" + std::to_string(i) + ", " + std::to_string(j) + ", " +
                           std::to_string(k) + ") is " + std::to_string(a) + ", outside [0, 1]");
        g.A[gi] = std::clamp(a, 0.0f, 1.0f);
        if (g.hasDirection) {
          glm::vec3 d((*X)[px], (*Y)[px], (*Z)[px]);
          if (!std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.z))
            throw InputError(name + ": direction at grid point (" + std::to_string(i) + ", " + std::to_string(j) + ", " +
                             std::to_string(k) + ") is not finite");
          // Directions are stored unit (or zero); only repair ones that are not, so files round-trip exactly.
          float len = glm::length(d);
          g.d[gi] = len <= 1e-6f ? glm::vec3(0.0f) : std::fabs(len - 1.0f) > 1e-4f ? d / len : d;
        }
      }
  out.attributes = img.attributes;
  return out;
}

}  // namespace aobake
