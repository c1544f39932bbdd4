// `aobake tclip` and `aobake inspect` end to end.
#include <gtest/gtest.h>

#include <thread>

#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "bake/runtime/tclip.h"
#include "cli_runner.h"
#include "bake/runtime/exr_io.h"
#include "formats/gltf_writer.h"
#include "mesh_builders.h"

namespace fs = std::filesystem;
using namespace aobake;
using namespace aobake::test;

TEST(CliTclip, WritesTheTableWithItsAxesAndError) {
  fs::path d = scratchDir("cli-tclip");
  RunResult r = runAobake("tclip -o " + q(d / "t.exr") + " --size 32");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("worst bilinear-interpolation error"), std::string::npos) << r.out;
  ExrImage img = readExr(d / "t.exr");
  ASSERT_EQ(img.width, 32);
  ASSERT_EQ(img.channels.size(), 1u);
  EXPECT_NE(img.attribute("aobake:xAxis"), nullptr);
  EXPECT_NE(img.attribute("aobake:yAxis"), nullptr);
  const auto& t = img.planes[0];
  // Texel centres on the end points: x = 0 is c = -1, x = 31 is c = 1; y = 0 is A = 0, y = 31 is A = 1.
  EXPECT_EQ(t[0], 0.0f);
  EXPECT_EQ(t[31 * 32 + 31], 1.0f);
  EXPECT_FLOAT_EQ(t[31 * 32 + 0], 1.0f);
  EXPECT_FLOAT_EQ(t[(31 / 2) * 32 + 31], tclipf(1.0f, 15.0f / 31.0f));
}

TEST(CliTclip, NumericMethodPrintsErrorFallingWithPoints) {
  fs::path d = scratchDir("cli-tclip-numeric");
  RunResult r = runAobake("tclip -o " + q(d / "n.exr") + " --method numeric --points 16384");
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  std::vector<std::pair<int, double>> rows;
  while (std::getline(in, line)) {
    int pts;
    double err, sec;
    if (std::sscanf(line.c_str(), " %d %lf %lf", &pts, &err, &sec) == 3) rows.push_back({pts, err});
  }
  ASSERT_EQ(rows.size(), 4u) << r.out;  // 256, 1024, 4096, 16384
  EXPECT_EQ(rows.back().first, 16384);
  EXPECT_LT(rows.back().second, rows.front().second / 4);
  EXPECT_EQ(runAobake("tclip -o " + q(d / "x.exr") + " --method magic").code, 2);
  // --json: the same rows and the table's bilinear error, as written into the file's header.
  RunResult j = runAobake("tclip -o " + q(d / "j.exr") + " --method numeric --points 16384 --json");
  ASSERT_EQ(j.code, 0) << j.err;
  nlohmann::json rep = nlohmann::json::parse(j.out);
  ASSERT_EQ(rep["numeric"].size(), rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(rep["numeric"][k]["points"].get<int>(), rows[k].first);
    EXPECT_NEAR(rep["numeric"][k]["maxError"].get<double>(), rows[k].second, 1e-3 * rows[k].second);  // %.3e above
  }
  EXPECT_EQ(rep["size"], 64);
  EXPECT_EQ(rep["method"], "numeric");
  const ExrImage img = readExr(d / "j.exr");
  EXPECT_FLOAT_EQ(float(rep["bilinearMaxError"].get<double>()),
                  std::get<float>(img.attribute("aobake:bilinearMaxError")->value));
}

// --version names the allocator; a build with jemalloc (cli/CMakeLists.txt) must run on it, with its
// compiled-in transparent huge pages, and the environment's MALLOC_CONF must still win over them.
TEST(CliVersion, NamesTheAllocatorTheProcessRunsOn) {
  RunResult r = runAobake("--version");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("aobake " AOBAKE_VERSION "\n", 0), 0u) << r.out;
#ifdef AOBAKE_WITH_JEMALLOC
  EXPECT_NE(r.out.find("allocator: jemalloc 5."), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("linked, but"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("transparent huge pages: always"), std::string::npos) << r.out;
  RunResult n = runAobake("--version", "MALLOC_CONF=thp:never");
  EXPECT_NE(n.out.find("transparent huge pages: never"), std::string::npos) << n.out;
#else
  EXPECT_NE(r.out.find("allocator: the default malloc (no allocator linked in)"), std::string::npos) << r.out;
#endif
}

// --version says whether the threads are pinned (cli/thread_pinning.h): on one CPU, or when the
// environment turns it off, they are not.
TEST(CliVersion, SaysWhetherThreadsArePinned) {
  RunResult one = runAobake("--version", "taskset -c 0");
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_NE(one.out.find("\nthreads not pinned (one CPU)\n"), std::string::npos) << one.out;
  RunResult off = runAobake("--version", "AOBAKE_PIN_THREADS=0");
  EXPECT_NE(off.out.find("\nthreads not pinned (AOBAKE_PIN_THREADS=0)\n"), std::string::npos) << off.out;
  if (std::thread::hardware_concurrency() >= 2) {
    RunResult all = runAobake("--version", "AOBAKE_PIN_THREADS=1");
    EXPECT_NE(all.out.find("\nthreads pinned to CPUs when they use all "), std::string::npos) << all.out;
  }
}

// --version names what deflates the EXR blocks (cli/exr_deflate.h): a build with libdeflate must have
// the process's compress2 be its own, which OpenEXR's calls then reach.
TEST(CliVersion, NamesTheExrDeflater) {
  RunResult r = runAobake("--version");
  ASSERT_EQ(r.code, 0) << r.err;
#ifdef AOBAKE_WITH_LIBDEFLATE
  EXPECT_NE(r.out.find("\nEXR deflate: libdeflate 1."), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("zlib"), std::string::npos) << r.out;
#else
  EXPECT_NE(r.out.find("\nEXR deflate: zlib (built without libdeflate)"), std::string::npos) << r.out;
#endif
}

TEST(CliInspect, ShowsGridsMapsAndReports) {
  fs::path d = scratchDir("cli-inspect");
  BlockMesh m;
  addBox(m, {-1, 0, -1}, {1, 2, 1}, false);
  writeGlb(d / "box.glb", m);
  ASSERT_EQ(runAobake("bake " + q(d / "box.glb") + " -o " + q(d / "out") + " --resolution 32 --samples 8 --grid 8 --grid-samples 32 -q").code, 0);
  RunResult g = runAobake("inspect " + q(d / "out" / "box.grid.exr"));
  ASSERT_EQ(g.code, 0) << g.err;
  EXPECT_NE(g.out.find("AO grid: 8 x 8 x 8 points"), std::string::npos) << g.out;
  EXPECT_NE(g.out.find("aobake:Am"), std::string::npos);
  RunResult a = runAobake("inspect " + q(d / "out" / "box.position.exr"));
  EXPECT_NE(a.out.find("covered texels:"), std::string::npos) << a.out;
  RunResult j = runAobake("inspect " + q(d / "out" / "box.bake.json"));
  EXPECT_NE(j.out.find("\"raysCast\""), std::string::npos);
  EXPECT_EQ(runAobake("inspect " + q(d / "nothing.exr")).code, 3);
}

// `aobake inspect BLOCK.glb`: the geometry as the bake sees it and whether its UV sets can carry a map.
TEST(CliInspect, TellsWhetherABlockBakesAsItIsOrNeedsUnwrap) {
  fs::path d = scratchDir("cli-inspect-block");
  BlockMesh box;
  addBox(box, {-1, 0, -1}, {1, 2, 1}, false);
  writeGlb(d / "box.glb", box);
  RunResult r = runAobake("inspect " + q(d / "box.glb") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json b = nlohmann::json::parse(r.out)["block"];
  EXPECT_EQ(b["triangles"], 12);
  EXPECT_EQ(b["bounds"]["min"], nlohmann::json::array({-1.0, 0.0, -1.0}));
  EXPECT_EQ(b["bounds"]["max"], nlohmann::json::array({1.0, 2.0, 1.0}));
  ASSERT_EQ(b["uvSets"].size(), 1u);
  EXPECT_TRUE(b["uvSets"][0]["usable"].get<bool>()) << b.dump(1);
  EXPECT_EQ(b["uvSets"][0]["zeroAreaFraction"], 0.0);
  EXPECT_EQ(b["advice"], "bakes as it is (TEXCOORD_0)");
  RunResult text = runAobake("inspect " + q(d / "box.glb"));
  EXPECT_NE(text.out.find("12 triangles"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("TEXCOORD_0:"), std::string::npos) << text.out;

  // Palette UVs (every UV triangle a point): unusable, with the measure named, and the way out.
  BlockMesh palette = box;
  for (auto& uv : palette.uvs) uv = {0.3f, 0.7f};
  writeGlb(d / "palette.glb", palette);
  r = runAobake("inspect " + q(d / "palette.glb") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  b = nlohmann::json::parse(r.out)["block"];
  ASSERT_EQ(b["uvSets"].size(), 1u);
  EXPECT_FALSE(b["uvSets"][0]["usable"].get<bool>());
  EXPECT_EQ(b["uvSets"][0]["zeroAreaFraction"], 1.0);
  EXPECT_NE(b["uvSets"][0]["reason"].get<std::string>().find("zero area"), std::string::npos) << b.dump(1);
  EXPECT_EQ(b["advice"], "no UV set can carry an AO map: bake with --unwrap");

  // No UVs at all.
  BlockMesh bare = box;
  bare.uvs.clear();
  writeGlb(d / "bare.glb", bare);
  r = runAobake("inspect " + q(d / "bare.glb") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  b = nlohmann::json::parse(r.out)["block"];
  EXPECT_TRUE(b["uvSets"].empty());
  EXPECT_EQ(b["advice"], "has no UV set: bake with --unwrap");

  // A broken block: the reader's message and exit 3.
  writeText(d / "broken.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [");
  r = runAobake("inspect " + q(d / "broken.gltf"));
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("broken.gltf"), std::string::npos) << r.err;
}
