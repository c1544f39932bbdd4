// `aobake compare A B`: error figures between two AO maps, or two manifests (assembled against
// reference, say: instances matched by name, per instance and pooled), over covered texels.
// Coverage comes from the block's position map (its A channel): for manifests through their blocks'
// NAME.bake.json, for a map NAME.ao.exr from NAME.position.exr beside it, or from an explicit mask file.
//
// Visible and all texels (DESIGN.md 5): the reference marks the texels no camera sees (in contact with
// another instance, or enclosed) in a hidden mask beside its maps (INSTANCE.hidden.exr, listed in its
// manifest as "hidden"). The figures are given twice: "overall" (and each instance's figures) over the
// visible texels, covered and not hidden by B's mask (nor below --hidden-below), the headline; and "all"
// over every covered texel. Without a mask beside B every covered texel is visible.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

namespace aobake {

struct CompareOptions {
  std::filesystem::path heatmap;  // write a heat-map PNG here (empty: none)
  std::filesystem::path mask;     // a position or normal map whose A channel is the coverage (maps only)
  double heatScale = 0.1;         // |A - B| drawn white at and above this
  double hiddenBelow = -1;        // > 0: also leave out of the visible figures the texels whose B (the truth)
                                  // is below this
  std::filesystem::path hidden;   // maps: B's hidden mask (default: NAME.hidden.exr beside B = NAME.ao.exr)
};

// Throws InputError naming the file when an input cannot be read or the two do not match.
nlohmann::json compareOutputs(const std::filesystem::path& a, const std::filesystem::path& b, const CompareOptions& opt);

}  // namespace aobake
