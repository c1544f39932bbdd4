// Benchmark: the run-time library (aobake::Runtime, what the C API wraps) on the sample dungeon. Bakes
// the sample kit small (128 x 128, 64 samples, 32-point grids), loads samples/layouts/dungeon.json's
// instances, and prints the level's first composite (which also makes the owner tables the Runtime keeps),
// then per model (cone, simple; plane lookup) the seconds to composite every instance again
// and the texel-neighbour evaluations per second; then moves one crate by 1 cm and prints how many
// maps the change marks and the seconds to recomposite them against compositing everything, and the
// seconds of a call for one small instance (the fixed cost of a call).
//   bench_runtime [--json] [--repeat N] [--serial]
//     --json: the same figures as one JSON object, for scripts/benchmarks.py;
//     --repeat N: each model's figure is the fastest of N whole-level composites (default 3);
//     --serial: composite on one thread (a serial ParallelFor hook), to see what the threads add.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "bake/pipeline/block_bake.h"
#include "bake/runtime/layout.h"
#include "bake/runtime/runtime.h"
#include "mesh_builders.h"

namespace fs = std::filesystem;
using namespace aobake;

namespace {
double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main(int argc, char** argv) {
  bool json = false, serial = false;
  int repeat = 3;
  for (int a = 1; a < argc; ++a) {
    if (std::strcmp(argv[a], "--json") == 0) json = true;
    else if (std::strcmp(argv[a], "--serial") == 0) serial = true;
    else if (std::strcmp(argv[a], "--repeat") == 0 && a + 1 < argc) repeat = std::max(1, std::atoi(argv[++a]));
    else {
      std::fprintf(stderr, "usage: bench_runtime [--json] [--repeat N] [--serial]\n");
      return 2;
    }
  }
  nlohmann::json J;
  auto say = [&](const char* fmt, auto... a) {
    if (!json) std::printf(fmt, a...);
  };
  const fs::path src = AOBAKE_SOURCE_DIR, d = test::scratchDir("bench-runtime");
  BakeOptions o;
  o.resolution = 128, o.samples = 64, o.distance = 1.0f, o.gridPoints = 32;
  const Layout layout = readLayout(src / "samples" / "layouts" / "dungeon.json");
  Runtime rt;
  if (serial) rt.options.parallel = [](size_t n, size_t, const RangeBody& body) { body(0, n); };
  std::vector<int> blockOf;
  for (const std::string& b : layout.blockNames) {
    bakeBlockFile(src / "samples" / "kit" / (b + ".glb"), d, o);
    blockOf.push_back(rt.loadBlock(d / (b + ".bake.json"), b));
  }
  std::vector<int> ids;
  for (const LayoutInstance& li : layout.instances) ids.push_back(rt.addInstance(blockOf[size_t(li.blockIndex)], li.transform, li.name));
  say("sample dungeon: %zu instances of %zu blocks, maps %d x %d, 32-point grids\n", ids.size(), blockOf.size(),
      o.resolution, o.resolution);
  J["instances"] = ids.size(), J["blocks"] = blockOf.size(), J["resolution"] = o.resolution, J["gridPoints"] = o.gridPoints;
  double allSeconds = 0;
  for (OcclusionModel m : {OcclusionModel::Cone, OcclusionModel::Simple}) {
    rt.options.model = m;
    uint64_t evals = 0;
    double s = 0;
    for (int r = 0; r < repeat; ++r) {
      evals = 0;
      auto t0 = std::chrono::steady_clock::now();
      rt.composite(ids, [&](const Runtime::Result& res) { evals += res.evaluations; });
      s = r == 0 ? seconds(t0) : std::min(s, seconds(t0));
      // The level's first composite also makes the owner tables, which the Runtime keeps for the next.
      if (m == OcclusionModel::Cone && r == 0) {
        say("first composite of the level (cone, owner tables made): %.3f s, %.4g evaluations/s\n", s, double(evals) / s);
        J["first"] = {{"model", "cone"}, {"seconds", s}, {"evaluations", evals}, {"evaluationsPerSecond", double(evals) / s}};
      }
    }
    if (m == OcclusionModel::Cone) {
      allSeconds = s;
      say("%8s %8s %12s %14s %14s\n", "model", "lookup", "seconds", "evaluations", "evaluations/s");
    }
    say("%8s %8s %12.3f %14.4g %14.4g\n", occlusionModelName(m), "plane", s, double(evals), double(evals) / s);
    J["models"].push_back({{"model", occlusionModelName(m)}, {"lookup", "plane"}, {"seconds", s},
                           {"evaluations", evals}, {"evaluationsPerSecond", double(evals) / s}});
  }
  rt.options.model = OcclusionModel::Cone;
  const char* const movedName = "crate-hall-0-a";
  const int moved = rt.findInstance(movedName);
  glm::dmat4 m = rt.instanceTransform(moved);
  m[3][0] += 0.01;
  rt.moveInstance(moved, m);
  const std::vector<int> dirty = rt.dirty();
  auto t0 = std::chrono::steady_clock::now();
  rt.composite(dirty, [](const Runtime::Result&) {});
  const double s = seconds(t0);
  say("moving %s by 1 cm marks %zu of %zu maps: recomposited in %.3f s (everything: %.3f s, %.1fx); per map %.2f ms "
      "against %.2f ms\n", movedName, dirty.size(), ids.size(), s, allSeconds, allSeconds / s, 1e3 * s / double(dirty.size()),
      1e3 * allSeconds / double(ids.size()));
  J["move"] = {{"instance", movedName}, {"marked", dirty.size()}, {"seconds", s}, {"allSeconds", allSeconds}};
  // The fixed cost of a call (owner tables kept): one small instance alone.
  const int one = ids.back();
  t0 = std::chrono::steady_clock::now();
  rt.composite({one}, [](const Runtime::Result&) {});
  const double s1 = seconds(t0);
  say("one instance (%s) alone: %.4f s\n", rt.instanceName(one).c_str(), s1);
  J["one"] = {{"instance", rt.instanceName(one)}, {"seconds", s1}};
  if (json) std::printf("%s\n", J.dump().c_str());
  return 0;
}
