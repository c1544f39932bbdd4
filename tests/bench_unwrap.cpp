// Benchmark: seconds to unwrap a ~100k-triangle block (bake/uv_unwrap.h), in memory (unwrapMesh) and from
// file to file (unwrapGltf: load, charts, LSCM, packing, the quality rasterization, writing the copy).
//   bench_unwrap [--resolution 1024] [--segments 320]
// Blocks: a UV sphere of 2 x segments x (segments/2 - 1) triangles (320: 101,760; smooth, every chart
// flattened with LSCM) and the bumpy heightfield terrain tile of bench_blocks.h (105,800 triangles).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "bake/uv/uv_unwrap.h"
#include "bench_blocks.h"
#include "formats/gltf_writer.h"
#include "mesh_builders.h"

using namespace aobake;
namespace fs = std::filesystem;

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

void run(const char* name, BlockMesh mesh, int res) {
  mesh.uvs.clear();
  UnwrapOptions opt;
  opt.resolution = res;
  double t0 = now();
  MeshUnwrap u = unwrapMesh(mesh, opt);
  double inMemory = now() - t0;
  const UnwrapReport& r = u.report;
  std::printf("%-8s %7zu triangles at %d: %.3f s in memory; charts %zu (%zu planar, %zu LSCM, %zu splits), "
              "utilization %.1f%%, stretch mean %.4f max %.4f, overlap %zu\n",
              name, r.triangles, res, inMemory, r.charts, r.planarCharts, r.lscmCharts, r.splits, 100 * r.utilization,
              r.meanStretch, r.maxStretch, r.overlapTexels);
  fs::path dir = fs::temp_directory_path() / "aobake-bench-unwrap";
  fs::create_directories(dir);
  writeGlb(dir / "in.glb", mesh);
  UnwrapResult f = unwrapGltf(dir / "in.glb", dir / "out.glb", opt);
  std::printf("%-8s file to file: %.3f s (TEXCOORD_%d, +%zu vertices at seams)\n", name, f.report.seconds, f.uvSet,
              f.report.addedVertices);
  fs::remove_all(dir);
}

}  // namespace

int main(int argc, char** argv) {
  int res = 1024, seg = 320;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--resolution")) res = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--segments")) seg = std::atoi(argv[i + 1]);
  }
  BlockMesh sphere;
  test::addSphere(sphere, {0, 0, 0}, 1.0f, seg, seg / 2);
  run("sphere", std::move(sphere), res);
  run("terrain", terrain(230), res);
  return 0;
}
