// A whole level as one Embree scene (the reference bake, DESIGN.md 5): one scene per block, an instance
// geometry per layout instance (geometry id = instance index). Transforms are given relative to a level
// origin chosen by the caller, so that a level far from the world origin keeps float precision.
#pragma once

#include <vector>

#include <embree3/rtcore.h>
#include <glm/glm.hpp>

#include "bake/trace/ray_scene.h"

namespace aobake {

class LevelScene {
 public:
  // blocks[instanceBlock[i]] is instance i's block; transforms[i]: block space -> level space.
  LevelScene(const std::vector<const BlockScene*>& blocks, const std::vector<int>& instanceBlock,
             const std::vector<glm::dmat4>& transforms);
  ~LevelScene();
  LevelScene(const LevelScene&) = delete;
  LevelScene& operator=(const LevelScene&) = delete;

  RTCScene handle() const { return scene_; }
  // A hit's face seen from the ray direction (level space): back faces of single-sided materials. The
  // test runs in the instance's block space, where the sign of dot(dir, normal) is that of level space.
  bool isBackface(const Hit& h, const glm::vec3& dir) const;

 private:
  RTCScene scene_ = nullptr;
  std::vector<const BlockScene*> instanceScene_;
  std::vector<glm::mat3> toBlock_;  // inverse linear part per instance
};

// A level origin for these world transforms: 0 when the level is near the world origin, else its centre
// rounded to a power of two, so that level-space coordinates stay small.
glm::dvec3 levelOrigin(const std::vector<Box3>& worldBoxes);

}  // namespace aobake
