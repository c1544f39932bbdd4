// Benchmark: assembly cost against level size. Generated layouts of 250, 500, 1000 and 2000 instances
// (rooms of 4 floor tiles, 8 walls and 2 crates on a grid) of three small blocks baked at 64 x 64; prints
// per size the seconds (compositing, writing, total) and texel-neighbour evaluations/s. Linear cost shows as
// constant seconds per instance.
//   bench_assemble [--sizes 250,500,1000,2000]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "bake/pipeline/block_bake.h"
#include "bake/pipeline/level_assembly.h"
#include "formats/gltf_writer.h"
#include "mesh_builders.h"

namespace fs = std::filesystem;
using namespace aobake;
using namespace aobake::test;
using nlohmann::json;

int main(int argc, char** argv) {
  std::vector<int> sizes = {250, 500, 1000, 2000};
  for (int i = 1; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], "--sizes")) {
      sizes.clear();
      std::stringstream s(argv[i + 1]);
      for (std::string t; std::getline(s, t, ',');) sizes.push_back(std::atoi(t.c_str()));
    }
  fs::path d = scratchDir("bench-assemble");
  BlockMesh floor, wall, crate;
  addBox(floor, {-2, -0.2f, -2}, {2, 0, 2}, false);
  addBox(wall, {-1.9f, 0, -0.1f}, {1.9f, 3, 0.1f}, false);
  addBox(crate, {-0.5f, 0, -0.5f}, {0.5f, 1, 0.5f}, false);
  writeGlb(d / "floor.glb", floor);
  writeGlb(d / "wall.glb", wall);
  writeGlb(d / "crate.glb", crate);
  BakeOptions o;
  o.resolution = 64, o.samples = 32, o.distance = 1.0f;
  for (const char* b : {"floor", "wall", "crate"}) bakeBlockFile(d / (std::string(b) + ".glb"), d / "baked", o);
  std::printf("%10s %12s %12s %12s %14s %14s %12s\n", "instances", "composite s", "write s", "total s", "evaluations",
              "evaluations/s", "ms/instance");
  for (int n : sizes) {
    json inst = json::array();
    int room = 0;
    while (int(inst.size()) < n) {
      int rx = room % 32, rz = room / 32;
      double ox = rx * 8.0, oz = rz * 8.0;
      for (int t = 0; t < 4 && int(inst.size()) < n; ++t)
        inst.push_back({{"block", "floor"}, {"translation", {ox + (t % 2) * 4 - 2, 0, oz + (t / 2) * 4 - 2}}});
      for (int w = 0; w < 8 && int(inst.size()) < n; ++w) {
        bool alongX = w < 4;
        double a = (w % 2) * 4 - 2, side = (w / 2 % 2) ? 4 : -4;
        json e = {{"block", "wall"}};
        if (alongX) e["translation"] = {ox + a, 0, oz + side};
        else e["translation"] = {ox + side, 0, oz + a}, e["rotation"] = {0, 0.70710678, 0, 0.70710678};
        inst.push_back(e);
      }
      for (int c = 0; c < 2 && int(inst.size()) < n; ++c)
        inst.push_back({{"block", "crate"}, {"translation", {ox - 3.3 + c * 1.1, 0, oz - 3.3}}});
      ++room;
    }
    json layout = {{"version", 1},
                   {"blocks", {{"floor", "baked/floor.bake.json"}, {"wall", "baked/wall.bake.json"}, {"crate", "baked/crate.bake.json"}}},
                   {"instances", inst}};
    fs::path lf = d / ("level" + std::to_string(n) + ".json");
    std::ofstream(lf) << layout.dump();
    json m = assembleLevel(lf, d / ("out" + std::to_string(n)), {});
    double cs = m["compositeSeconds"], ws = m["writeSeconds"], total = m["seconds"];
    std::printf("%10d %12.2f %12.2f %12.2f %14.3g %14.3g %12.2f\n", n, cs, ws, total, m["totals"]["evaluations"].get<double>(),
                m["evaluationsPerSecond"].get<double>(), 1000.0 * cs / n);
    fs::remove_all(d / ("out" + std::to_string(n)));
  }
  return 0;
}
