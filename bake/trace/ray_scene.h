// The Embree 3 scene of one building block (DESIGN.md 3.2): its triangles, their unit geometric
// normals (counter-clockwise = front) and which are double-sided, so a hit can be classified as a
// front or a back face. One process-wide Embree device with an error callback registered first thing.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/glm.hpp>

#include "bake/runtime/block_mesh.h"

namespace aobake {

// The process's Embree device (created on first use). Throws Error if Embree reported an error.
RTCDevice embreeDevice();
// Pins the instruction set Embree's kernels use ("sse2", "sse4.2", "avx", "avx2", "avx512"; "" = the
// best the CPU has, Embree's default) before the device is first used: --isa. Throws UsageError for
// another name, Error when the device exists already with another setting.
void setEmbreeIsa(const std::string& isa);
// What setEmbreeIsa asked for ("" = Embree's choice).
const std::string& embreeIsa();
// Throws Error with Embree's last message if one was reported since the previous call.
void checkEmbree(const char* what);

class BlockScene {
 public:
  // ignoreBackfaces: back faces of single-sided materials let rays through (an intersection filter).
  // robust: Embree's robust traversal (RTC_SCENE_FLAG_ROBUST), which the grid bake needs (see the
  // constructor); the map bake does without it in a frame near its block (rayFrameOrigin).
  BlockScene(const BlockMesh& mesh, bool ignoreBackfaces, bool robust = true);
  ~BlockScene();
  BlockScene(const BlockScene&) = delete;
  BlockScene& operator=(const BlockScene&) = delete;

  RTCScene handle() const { return scene_; }
  const glm::vec3& triNormal(uint32_t prim) const { return normals_[prim]; }
  bool doubleSided(uint32_t prim) const { return doubleSided_[prim] != 0; }
  // A hit on a single-sided triangle from behind (dir in the triangle's own space).
  bool isBackface(uint32_t prim, const glm::vec3& dir) const {
    return !doubleSided_[prim] && glm::dot(dir, normals_[prim]) > 0.0f;
  }
  const Box3& bounds() const { return bounds_; }
  // Size used to make ray-origin offsets scale-aware: the largest extent (or 1e-30 if degenerate).
  float scale() const { return scale_; }
  size_t triangleCount() const { return normals_.size(); }

 private:
  RTCScene scene_ = nullptr;
  std::vector<glm::vec3> normals_;
  std::vector<uint8_t> doubleSided_;
  Box3 bounds_;
  float scale_ = 1.0f;
};

// Where a block's map-bake frame puts its origin: its bounding box's centre rounded to a float on each
// axis where the box lies farther from 0 than its own extent there, else 0 (a block modelled around its
// origin keeps its coordinates). Vertex coordinates minus this origin are exact in float (Sterbenz), and
// points near the block get the precision of a block at the origin: a block exported 1000 times its size
// from the origin has float steps of 1/16000 of its size, so a texel sample on a concave edge rounds off
// the surface and half of its rays leak (a closed box there leaked 1e-4 to 6e-4 of its rays with robust
// traversal, none in this frame).
glm::dvec3 rayFrameOrigin(const Box3& bounds);
// The mesh moved by -origin (positions in double, rounded once).
BlockMesh meshInFrame(BlockMesh mesh, const glm::dvec3& origin);

// One ray against a scene. Origin and direction in the scene's space; tfar may be INFINITY.
struct Hit {
  bool hit = false;
  unsigned prim = RTC_INVALID_GEOMETRY_ID;
  unsigned inst = RTC_INVALID_GEOMETRY_ID;  // instance id in a level scene, else invalid
  float t = 0;
};

inline Hit traceRay(RTCScene scene, RTCIntersectContext& ctx, const glm::vec3& org, const glm::vec3& dir, float tfar) {
  RTCRayHit rh;
  rh.ray.org_x = org.x, rh.ray.org_y = org.y, rh.ray.org_z = org.z;
  rh.ray.dir_x = dir.x, rh.ray.dir_y = dir.y, rh.ray.dir_z = dir.z;
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = tfar;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene, &ctx, &rh);
  Hit h;
  h.hit = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
  h.prim = rh.hit.primID;
  h.inst = rh.hit.instID[0];
  h.t = rh.ray.tfar;
  return h;
}

// Whether anything stops one ray before tfar (rtcOccluded1: any hit ends the traversal).
inline bool rayOccluded(RTCScene scene, RTCIntersectContext& ctx, const glm::vec3& org, const glm::vec3& dir, float tfar) {
  RTCRay r;
  r.org_x = org.x, r.org_y = org.y, r.org_z = org.z;
  r.dir_x = dir.x, r.dir_y = dir.y, r.dir_z = dir.z;
  r.tnear = 0.0f, r.tfar = tfar, r.time = 0.0f;
  r.mask = 0xFFFFFFFFu, r.id = 0, r.flags = 0;
  rtcOccluded1(scene, &ctx, &r);
  return r.tfar < 0.0f;  // Embree sets tfar to -inf on a hit
}

// Up to 16 rays traced together (rtcOccluded16 / rtcIntersect16): the bakes' rays of one texel or grid
// point share an origin, and Embree's 16-wide packet traversal (two 8-wide halves on AVX2) casts them
// faster than one at a time. Lanes past count() are masked off.
struct RayPacket16 {
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  unsigned count = 0;

  // Lanes [0, m) from org, with the directions already written to rh.ray.dir_x/y/z.
  void fill(const glm::vec3& org, unsigned m, float tfar) {
    count = m;
    for (unsigned q = 0; q < m; ++q) {
      rh.ray.org_x[q] = org.x, rh.ray.org_y[q] = org.y, rh.ray.org_z[q] = org.z;
      rh.ray.tnear[q] = 0.0f, rh.ray.tfar[q] = tfar, rh.ray.time[q] = 0.0f;
      rh.ray.mask[q] = 0xFFFFFFFFu, rh.ray.id[q] = q, rh.ray.flags[q] = 0;
    }
  }
  void setValid() {
    for (unsigned q = 0; q < 16; ++q) valid[q] = q < count ? -1 : 0;
  }
  // Occlusion only: afterwards occluded(q) says whether lane q hit anything before its tfar.
  void occluded(RTCScene scene, RTCIntersectContext& ctx) {
    setValid();
    rtcOccluded16(valid, scene, &ctx, &rh.ray);
  }
  bool occluded(unsigned q) const { return rh.ray.tfar[q] < 0.0f; }  // Embree sets tfar to -inf on a hit
  // Closest hits: afterwards hit(q) is lane q's.
  void intersect(RTCScene scene, RTCIntersectContext& ctx) {
    setValid();
    for (unsigned q = 0; q < 16; ++q) {
      rh.hit.geomID[q] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID[q] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][q] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, scene, &ctx, &rh);
  }
  Hit hit(unsigned q) const {
    Hit h;
    h.hit = rh.hit.geomID[q] != RTC_INVALID_GEOMETRY_ID;
    h.prim = rh.hit.primID[q];
    h.inst = rh.hit.instID[0][q];
    h.t = rh.ray.tfar[q];
    return h;
  }
  glm::vec3 dir(unsigned q) const { return {rh.ray.dir_x[q], rh.ray.dir_y[q], rh.ray.dir_z[q]}; }
};

}  // namespace aobake
