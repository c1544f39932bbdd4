#include "bake/trace/level_scene.h"

#include <cmath>

namespace aobake {

LevelScene::LevelScene(const std::vector<const BlockScene*>& blocks, const std::vector<int>& instanceBlock,
                       const std::vector<glm::dmat4>& transforms) {
  RTCDevice dev = embreeDevice();
  scene_ = rtcNewScene(dev);
  // No robust traversal, as the map bake's block scenes (ray_scene.cpp): a lone block's reference is its bake.
  instanceScene_.resize(transforms.size());
  toBlock_.resize(transforms.size());
  for (size_t i = 0; i < transforms.size(); ++i) {
    const BlockScene* b = blocks[size_t(instanceBlock[i])];
    instanceScene_[i] = b;
    toBlock_[i] = glm::mat3(glm::inverse(glm::dmat3(transforms[i])));
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, b->handle());
    float m[16];
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m[c * 4 + r] = float(transforms[i][c][r]);
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, m);
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(scene_, g, unsigned(i));
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(scene_);
  checkEmbree("building the level's Embree scene");
}

LevelScene::~LevelScene() {
  if (scene_) rtcReleaseScene(scene_);
}

bool LevelScene::isBackface(const Hit& h, const glm::vec3& dir) const {
  if (h.inst >= instanceScene_.size()) return false;
  return instanceScene_[h.inst]->isBackface(h.prim, toBlock_[h.inst] * dir);
}

glm::dvec3 levelOrigin(const std::vector<Box3>& boxes) {
  Box3 all;
  for (const auto& b : boxes)
    if (!b.empty()) all.extend(b.lo), all.extend(b.hi);
  if (all.empty()) return glm::dvec3(0.0);
  glm::dvec3 c = (glm::dvec3(all.lo) + glm::dvec3(all.hi)) * 0.5;
  double size = std::max(1e-30, double(all.maxExtent()));
  if (glm::length(c) <= 4.0 * size) return glm::dvec3(0.0);
  double step = std::exp2(std::ceil(std::log2(size)));
  return glm::round(c / step) * step;
}

}  // namespace aobake
