// Texels pressed against another instance of a level (DESIGN.md 5, "Visible texels and contacts"): the
// reference bake's test for faces no camera sees. A chair's foot standing on a floor has its ray origins
// offset along its normal to beyond the floor's surface; its rays escape and a literal ray tracer calls
// it open (V ~ 1). The probe finds such texels directly: a short segment that starts slightly behind the
// texel's sample point and runs along its geometric normal, from -behind to +contactDistance, tested
// against every *other* instance whose box it can reach (the texel's own block is left out: its own
// geometry is already in its bake). Any hit, front or back face, is a contact.
//
// The segment starts behind the texel so that a neighbour's surface coplanar with the texel (a flush
// contact, within float rounding) is found whichever side of the texel rounding put it. `behind` is kept
// small (a 64th of the contact distance) so that a neighbour a little way behind a thin receiver (a
// poster a few millimetres in front of a wall) does not count for its front face.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "bake/runtime/box_index.h"
#include "bake/trace/ray_scene.h"
#include "bake/trace/texel_raster.h"

namespace aobake {

class ContactProbe {
 public:
  // instanceScene[i]: instance i's block scene; toLevel[i]: its block space -> level space (metres).
  ContactProbe(const std::vector<const BlockScene*>& instanceScene, const std::vector<glm::dmat4>& toLevel);

  // For instance i's texels: 1 where more than half of a covered texel's sample points are in contact
  // with another instance within `contactDistance` (level-space metres), else 0. Deterministic; runs
  // over the texels in parallel.
  std::vector<uint8_t> contacts(size_t instance, const TexelMap& texels, double contactDistance) const;

 private:
  std::vector<const BlockScene*> scene_;
  std::vector<glm::dmat4> toLevel_, fromLevel_;
  std::vector<Box3> boxes_;  // level-space bounds per instance
  BoxIndex index_;
};

}  // namespace aobake
