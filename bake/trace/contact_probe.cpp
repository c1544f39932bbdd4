// Contact probe: see contact_probe.h.
#include "bake/trace/contact_probe.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <glm/gtc/matrix_inverse.hpp>

#include "bake/runtime/compositor.h"  // transformBox

namespace aobake {

namespace {

std::vector<Box3> levelBoxes(const std::vector<const BlockScene*>& scenes, const std::vector<glm::dmat4>& toLevel) {
  std::vector<Box3> boxes(scenes.size());
  for (size_t i = 0; i < scenes.size(); ++i) boxes[i] = transformBox(scenes[i]->bounds(), toLevel[i]);
  return boxes;
}

Box3 grown(Box3 b, float by) {
  if (b.empty()) return b;
  b.lo -= glm::vec3(by);
  b.hi += glm::vec3(by);
  return b;
}

}  // namespace

ContactProbe::ContactProbe(const std::vector<const BlockScene*>& instanceScene, const std::vector<glm::dmat4>& toLevel)
    : scene_(instanceScene), toLevel_(toLevel), boxes_(levelBoxes(instanceScene, toLevel)), index_(boxes_) {
  fromLevel_.reserve(toLevel.size());
  for (const auto& m : toLevel) fromLevel_.push_back(glm::inverse(m));
}

std::vector<uint8_t> ContactProbe::contacts(size_t i, const TexelMap& texels, double contactDistance) const {
  std::vector<uint8_t> out(texels.texels(), 0);
  if (!(contactDistance > 0) || boxes_[i].empty()) return out;
  const double behind = contactDistance / 64.0;
  std::vector<uint32_t> others;
  for (uint32_t j : index_.overlapping(grown(boxes_[i], float(contactDistance) * 1.01f)))
    if (j != i && !boxes_[j].empty()) others.push_back(j);
  if (others.empty()) return out;
  const glm::dmat4& M = toLevel_[i];
  const glm::dmat3 N = glm::inverseTranspose(glm::dmat3(M));
  const float tfar = float(behind + contactDistance);

  tbb::parallel_for(tbb::blocked_range<size_t>(0, texels.texels(), 1024), [&](const tbb::blocked_range<size_t>& r) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (size_t t = r.begin(); t != r.end(); ++t) {
      if (!texels.covered[t]) continue;
      const uint32_t sb = texels.sampleBegin[t], se = texels.sampleBegin[t + 1];
      uint32_t inContact = 0;
      for (uint32_t s = sb; s < se; ++s) {
        const TexelSample& ts = texels.samples[s];
        const glm::dvec3 p = glm::dvec3(M * glm::dvec4(glm::dvec3(ts.p), 1.0));
        glm::dvec3 n = N * glm::dvec3(ts.ng);
        const double nl = glm::length(n);
        if (!(nl > 0)) continue;
        n /= nl;
        const glm::dvec3 start = p - behind * n, end = p + contactDistance * n;
        Box3 seg;
        seg.extend(glm::vec3(start)), seg.extend(glm::vec3(end));
        seg = grown(seg, float(behind));
        bool hit = false;
        for (uint32_t j : others) {
          const Box3& b = boxes_[j];
          if (seg.lo.x > b.hi.x || seg.hi.x < b.lo.x || seg.lo.y > b.hi.y || seg.hi.y < b.lo.y || seg.lo.z > b.hi.z ||
              seg.hi.z < b.lo.z)
            continue;
          // The segment in j's block space: o + t * dir for t in [0, tfar], t in level-space metres.
          const glm::dvec3 o = glm::dvec3(fromLevel_[j] * glm::dvec4(start, 1.0));
          const glm::dvec3 d = glm::dmat3(fromLevel_[j]) * n;
          RTCRay ray;
          ray.org_x = float(o.x), ray.org_y = float(o.y), ray.org_z = float(o.z);
          ray.dir_x = float(d.x), ray.dir_y = float(d.y), ray.dir_z = float(d.z);
          ray.tnear = 0.0f;
          ray.tfar = tfar;
          ray.time = 0.0f;
          ray.mask = 0xFFFFFFFFu;
          ray.id = 0;
          ray.flags = 0;
          rtcOccluded1(scene_[j]->handle(), &ctx, &ray);
          if (ray.tfar < 0.0f) {
            hit = true;
            break;
          }
        }
        inContact += hit;
      }
      out[t] = 2 * inContact > se - sb ? 1 : 0;
    }
  });
  checkEmbree("probing the level's contacts");
  return out;
}

}  // namespace aobake
