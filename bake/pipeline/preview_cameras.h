// The named cameras of `aobake preview --view NAME` / `--views`: a fixed set of six, computed from the
// scene, so that scripts (scripts/evaluate.py) measure the screen-space error (DESIGN.md 5) from the
// same places on every run. In this order:
//
//   se, sw, nw, ne  three-quarter views from the south-east, south-west, north-west and north-east:
//                   azimuth 45, 135, 225, 315 degrees (from +X towards +Z), elevation 35 degrees,
//                   framed as automaticCamera. Compass: north = -Z, east = +X (glTF's forward is -Z; the
//                   sample layouts name their corners so). `se` IS automaticCamera (bit for bit), the
//                   view of `preview` without --camera, so existing pictures keep their camera.
//   top             straight down (framedCamera with back = +Y): the picture's up is -Z (north).
//   eye             a player's view: an eye kEyeHeight above the floor, inside the level, looking
//                   across it kEyePitchDown degrees below the horizon, vertical field of view kEyeFovY.
//
// The eye's rule (deterministic: fixed grids, serial, ties to the first in grid order):
// 1. The eye height h = min(kEyeHeight, kEyeShare x the height of the corners' box): a person's eye in
//    any level of a storey (3.1 m) or more; in a lower scene, the share of its height that a person's
//    eye has of a storey, so that the eye stays below the wall tops (horizontal rays must meet them)
//    and a room built at 1e-4 scale is seen as at 1 m (the eye 1.7e-4 m up, not 1.7 m above it). The
//    height, not the width: a wide, low scene is no taller for being wide.
// 2. Places to stand: on a grid of up to 64 x 64 vertical columns over the box (64 along its longer
//    horizontal side, square cells), every surface a downward ray meets (up to 32 per column, so floors
//    under ceilings and storeys are found) whose front faces up (normal within 45 degrees of +Y) and
//    has h of free space above it.
// 3. The floor: places' heights in bins of h / 4 above the box's bottom; the bin with most places
//    (ties: the lowest) is the floor, the others (props, wall tops, upper storeys) are left out.
// 4. From each floor place the eye E = place + h up casts 16 horizontal rays (every 22.5 degrees).
//    A place whose rays meet geometry closer than 0.3 m (a body's half width; scaled by h / kEyeHeight)
//    is too close to a wall; one whose rays all miss sees nothing. The eye stands where most rays meet
//    geometry (the most enclosed: inside the level, not outside its outer walls), then where the
//    longest of them is longest, and looks along that ray, pitched down: a view across the level (from
//    a room's corner across to the opposite one, or through doorways into the next rooms) that shows
//    wall feet, floors at grazing angles and the seams between blocks.
// 5. No such place (a lone block, a scene of props with nothing around them): a low view from outside,
//    framedCamera at azimuth 45 and elevation 10 degrees with the given field of view; `log` says so.
// When comparing, the eye searches the first scene (the two normally share their geometry) and the box
// holds both scenes' corners.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "bake/pipeline/block_bake.h"
#include "bake/pipeline/preview_render.h"

namespace aobake {

enum class PreviewView { SouthEast, SouthWest, NorthWest, NorthEast, Top, Eye };

inline constexpr double kEyeHeight = 1.7;     // metres: a player's eye above the floor
inline constexpr double kEyeShare = 0.55;     // at most this share of the scene's height (1.7 m of 3.1 m)
inline constexpr double kEyeFovY = 60.0;      // degrees: a first-person view (about 90 across at 16:9)
inline constexpr double kEyePitchDown = 10.0; // degrees below the horizon: the floor from 2 m ahead at 1.7 m

// All six in the order above.
const std::vector<PreviewView>& previewViews();
std::string previewViewName(PreviewView v);
std::vector<std::string> previewViewNames();
std::optional<PreviewView> parsePreviewView(const std::string& name);

// The camera of view v. scene: what the eye view searches; corners: the points framed and sized
// (sceneCorners of every scene shown); aspect = width / height; fovY: the framed views' vertical field
// of view (the eye has kEyeFovY unless it falls back). Throws like renderPreview for bad scenes.
PreviewCamera previewViewCamera(PreviewView v, const PreviewScene& scene, const std::vector<glm::dvec3>& corners,
                                double aspect, double fovY, const LogFn& log = {});

}  // namespace aobake
