// The sample kit and layouts (samples/): they regenerate byte-identically, every kit block has clean
// UVs (no overlap, no zero-area UV triangle, inside [0,1]) and loads, and the layouts read.
#include <gtest/gtest.h>

#include <filesystem>

#include "bake/trace/texel_raster.h"
#include "formats/gltf_reader.h"
#include "bake/runtime/layout.h"

namespace fs = std::filesystem;
using namespace aobake;

TEST(Samples, KitAndLayoutsRegenerateByteIdentically) {
  std::string src = AOBAKE_SOURCE_DIR;
  EXPECT_EQ(std::system(("cd '" + src + "' && python3 scripts/gen_kit.py --check -q").c_str()), 0);
  EXPECT_EQ(std::system(("cd '" + src + "' && python3 scripts/gen_layouts.py --check -q").c_str()), 0);
}

TEST(Samples, EveryKitBlockHasCleanUvs) {
  size_t blocks = 0;
  for (const auto& e : fs::directory_iterator(fs::path(AOBAKE_SOURCE_DIR) / "samples" / "kit")) {
    if (e.path().extension() != ".glb") continue;
    SCOPED_TRACE(e.path().filename().string());
    GltfLoadResult r = loadGltf(e.path());
    EXPECT_EQ(r.degenerateTriangles, 0u);
    EXPECT_TRUE(r.warnings.empty());
    for (int res : {512, 1024}) {
      TexelMap t = rasterizeTexels(r.mesh, {res, res, 1});
      EXPECT_EQ(t.overlapTexels, 0u) << res;
      EXPECT_EQ(t.zeroAreaUvTriangles, 0u);
      EXPECT_EQ(t.outsideUvTriangles, 0u);
      EXPECT_GT(double(t.coveredTexels) / double(t.texels()), 0.4) << res;
    }
    ++blocks;
  }
  EXPECT_GE(blocks, 10u);
}

TEST(Samples, LayoutsRead) {
  fs::path d = fs::path(AOBAKE_SOURCE_DIR) / "samples" / "layouts";
  EXPECT_GE(readLayout(d / "room.json").instances.size(), 10u);
  EXPECT_GE(readLayout(d / "dungeon.json").instances.size(), 100u);
  EXPECT_GE(readLayout(d / "stress.json").instances.size(), 2000u);
}
