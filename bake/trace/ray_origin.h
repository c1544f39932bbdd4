// Robust ray origins (Wächter & Binder, "A Fast and Robust Method for Avoiding Self-Intersection",
// Ray Tracing Gems ch. 6), made scale-aware: the fixed-point offset and the threshold below which it
// applies are relative to the scene's size instead of the paper's absolute 1/32 and 1/65536, so a block
// scaled by 1e-4 or 1e4 bakes the same as at 1 m. Away from zero the offset is 256 float ulps per
// component, which is already relative to the magnitude of the coordinates.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

namespace aobake {

// p: a point on the surface; n: unit geometric normal on the side the ray leaves from;
// sceneScale: the scene's largest extent (metres), > 0.
inline glm::vec3 offsetRayOrigin(const glm::vec3& p, const glm::vec3& n, float sceneScale) {
  const float originThreshold = sceneScale * (1.0f / 32.0f);
  const float floatScale = sceneScale * (1.0f / 65536.0f);
  const float intScale = 256.0f;
  glm::vec3 out;
  for (int k = 0; k < 3; ++k) {
    int32_t ofi = int32_t(intScale * n[k]);
    int32_t bits = std::bit_cast<int32_t>(p[k]);
    float pi = std::bit_cast<float>(bits + ((p[k] < 0) ? -ofi : ofi));
    out[k] = std::fabs(p[k]) < originThreshold ? p[k] + floatScale * n[k] : pi;
  }
  return out;
}

}  // namespace aobake
