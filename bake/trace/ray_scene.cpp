#include "bake/trace/ray_scene.h"

#include <algorithm>
#include <iterator>
#include <mutex>

#include "bake/runtime/errors.h"

namespace aobake {
namespace {

std::mutex gEmbreeMutex;
std::string gEmbreeError;
std::string gEmbreeIsa;
bool gDeviceMade = false;

void onEmbreeError(void*, RTCError code, const char* str) {
  std::lock_guard<std::mutex> lock(gEmbreeMutex);
  if (gEmbreeError.empty()) gEmbreeError = "Embree error " + std::to_string(int(code)) + ": " + (str ? str : "");
}

// Back faces of single-sided triangles do not stop the ray (--ignore-backfaces). The ray arrives in
// the space of the geometry (instance space in a level scene), the same space as the stored normals.
void backfaceFilter(const RTCFilterFunctionNArguments* args) {
  const auto* scene = static_cast<const BlockScene*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    unsigned prim = RTCHitN_primID(args->hit, args->N, i);
    glm::vec3 dir(RTCRayN_dir_x(args->ray, args->N, i), RTCRayN_dir_y(args->ray, args->N, i),
                  RTCRayN_dir_z(args->ray, args->N, i));
    if (scene->isBackface(prim, dir)) args->valid[i] = 0;
  }
}

}  // namespace

void setEmbreeIsa(const std::string& isa) {
  static const char* const known[] = {"", "sse2", "sse4.2", "avx", "avx2", "avx512"};
  if (std::find(std::begin(known), std::end(known), isa) == std::end(known))
    throw UsageError("--isa " + isa + ": expected sse2, sse4.2, avx, avx2 or avx512");
  std::lock_guard<std::mutex> lock(gEmbreeMutex);
  if (gDeviceMade && isa != gEmbreeIsa) throw Error(ExitCode::Failure, "the Embree device exists already; set the ISA first");
  gEmbreeIsa = isa;
}

const std::string& embreeIsa() { return gEmbreeIsa; }

RTCDevice embreeDevice() {
  static RTCDevice device = [] {
    std::string config;
    {
      std::lock_guard<std::mutex> lock(gEmbreeMutex);
      gDeviceMade = true;
      if (!gEmbreeIsa.empty()) config = "isa=" + gEmbreeIsa;
    }
    RTCDevice d = rtcNewDevice(config.empty() ? nullptr : config.c_str());
    if (!d) throw Error(ExitCode::Failure, "cannot create the Embree device (error " +
                                               std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
    rtcSetDeviceErrorFunction(d, &onEmbreeError, nullptr);
    return d;
  }();
  return device;
}

void checkEmbree(const char* what) {
  std::lock_guard<std::mutex> lock(gEmbreeMutex);
  if (!gEmbreeError.empty()) {
    std::string e = std::move(gEmbreeError);
    gEmbreeError.clear();
    throw Error(ExitCode::Failure, std::string(what) + ": " + e);
  }
}

BlockScene::BlockScene(const BlockMesh& mesh, bool ignoreBackfaces, bool robust) {
  RTCDevice dev = embreeDevice();
  scene_ = rtcNewScene(dev);
  // Robust traversal (conservative box tests, watertight Pluecker triangle tests) for the grid bake: a
  // grid point lying exactly on a sheet on a grid plane finds both of its sides only with it
  // (GridBake.PointsOnASheetTakeBothSides). The map bake's rays start off the surface; without robust
  // traversal they cast 14 % faster (the heightfield at 256 x 256) and a closed box leaks 1e-7 of its
  // rays near its origin (6 to 8 rays of 55 M; none with it), but 4e-3 when the box sits 1000 times its
  // size from the origin, so the map bake casts in a frame near its block (rayFrameOrigin). Embree's
  // default build quality: on the heightfield at 256 x 256 the high-quality build took 0.15 to 0.23 s
  // against 0.035 and traced 1 to 3 % faster at 512 and 1024 samples, slower overall; the low one
  // neither built nor traced measurably faster.
  if (robust) rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
  const size_t nt = mesh.triangles.size();
  normals_.resize(nt);
  doubleSided_.resize(nt);
  RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), mesh.positions.size()));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), nt));
  checkEmbree("creating the block's Embree geometry");
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    vb[3 * i] = mesh.positions[i].x, vb[3 * i + 1] = mesh.positions[i].y, vb[3 * i + 2] = mesh.positions[i].z;
  }
  for (size_t t = 0; t < nt; ++t) {
    const auto& tri = mesh.triangles[t];
    ib[3 * t] = tri.x, ib[3 * t + 1] = tri.y, ib[3 * t + 2] = tri.z;
    glm::vec3 a = mesh.positions[tri.x], b = mesh.positions[tri.y], c = mesh.positions[tri.z];
    glm::dvec3 n = glm::cross(glm::dvec3(b) - glm::dvec3(a), glm::dvec3(c) - glm::dvec3(a));
    double len = glm::length(n);
    normals_[t] = len > 0 ? glm::vec3(n / len) : glm::vec3(0, 0, 1);
    doubleSided_[t] = mesh.doubleSided(t) ? 1 : 0;
    bounds_.extend(a), bounds_.extend(b), bounds_.extend(c);
  }
  if (ignoreBackfaces) {
    rtcSetGeometryUserData(geom, this);
    rtcSetGeometryIntersectFilterFunction(geom, &backfaceFilter);
    rtcSetGeometryOccludedFilterFunction(geom, &backfaceFilter);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene_, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene_);
  checkEmbree("building the block's Embree scene");
  float s = bounds_.maxExtent();
  scale_ = s > 0 && std::isfinite(s) ? s : 1e-30f;
}

glm::dvec3 rayFrameOrigin(const Box3& b) {
  glm::dvec3 o(0.0);
  if (b.empty()) return o;
  for (int k = 0; k < 3; ++k) {
    const double lo = b.lo[k], hi = b.hi[k];
    // Farther from 0 than the extent: lo and hi share a sign, and v - o is exact for v in [lo, hi].
    if (std::min(std::fabs(lo), std::fabs(hi)) > hi - lo) o[k] = double(float(0.5 * (lo + hi)));
  }
  return o;
}

BlockMesh meshInFrame(BlockMesh mesh, const glm::dvec3& origin) {
  if (origin != glm::dvec3(0.0))
    for (auto& p : mesh.positions) p = glm::vec3(glm::dvec3(p) - origin);
  return mesh;
}

BlockScene::~BlockScene() {
  if (scene_) rtcReleaseScene(scene_);
}

}  // namespace aobake
