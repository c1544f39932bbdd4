// AO grid files, NAME.grid.exr (DESIGN.md 8, normative): float32 channels A and, unless baked without
// direction, X, Y, Z (the average occluded direction d). A grid of nx x ny x nz points is one image of
// (nx*nz) x ny pixels: pixel (i + k*nx, j) holds grid point (i, j, k). Typed header attributes:
// aobake:resolution (v3i), aobake:bounds (box3f, block space; also aobake:boundsMin/aobake:boundsMax as
// v3f for tools that do not know box3f), aobake:distance (float, inf when unbounded), aobake:Am (float),
// aobake:raysPerPoint (int), aobake:modelToGrid (m44f: block space to [0,1]^3), plus the common ones.
#pragma once

#include <filesystem>

#include "bake/runtime/ao_grid.h"
#include "bake/runtime/exr_io.h"

namespace aobake {

// `extra` holds the common attributes (version, command, bake parameters) to add to the header.
void writeGridFile(const std::filesystem::path& target, const AoGrid& grid, const std::vector<ExrAttribute>& extra = {});

struct GridFile {
  AoGrid grid;
  std::vector<ExrAttribute> attributes;  // every header attribute as read
};

// Reads and validates a grid file; throws InputError naming the file and what is wrong.
GridFile readGridFile(const std::filesystem::path& file);

// Validates an EXR image already read (readGridFile reads the file and calls this; fuzzers and tests call
// it on readExrFromMemory's image). `name` names the file in messages.
GridFile gridFromExr(const ExrImage& image, const std::string& name);

}  // namespace aobake
