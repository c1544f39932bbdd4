// `aobake compare A B`: error figures between two AO maps, or two manifests (assembled against
// reference, say: instances matched by name, per instance and pooled), over covered texels.
// Coverage comes from the block's position map (its A channel): for manifests through their blocks'
// NAME.bake.json, for a map NAME.ao.exr from NAME.position.exr beside it, or from an explicit mask file.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

namespace aobake {

struct CompareOptions {
  std::filesystem::path heatmap;  // write a heat-map PNG here (empty: none)
  std::filesystem::path mask;     // a position or normal map whose A channel is the coverage (maps only)
  double heatScale = 0.1;         // |A - B| drawn white at and above this
  double hiddenBelow = -1;        // > 0: leave out texels whose B (the truth) is below this: faces pressed
                                  // against other geometry, which no camera sees
};

// Throws InputError naming the file when an input cannot be read or the two do not match.
nlohmann::json compareOutputs(const std::filesystem::path& a, const std::filesystem::path& b, const CompareOptions& opt);

}  // namespace aobake
