// The Embree 3 scene of one building block (DESIGN.md 3.2): its triangles, their unit geometric
// normals (counter-clockwise = front) and which are double-sided, so a hit can be classified as a
// front or a back face. One process-wide Embree device with an error callback registered first thing.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/glm.hpp>

#include "bake/block_mesh.h"

namespace aobake {

// The process's Embree device (created on first use). Throws Error if Embree reported an error.
RTCDevice embreeDevice();
// Throws Error with Embree's last message if one was reported since the previous call.
void checkEmbree(const char* what);

class BlockScene {
 public:
  // ignoreBackfaces: back faces of single-sided materials let rays through (an intersection filter).
  BlockScene(const BlockMesh& mesh, bool ignoreBackfaces);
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

}  // namespace aobake
