// The corpus of malformed inputs (tests/malformed/: made by scripts/gen_malformed.py, plus the fuzzers'
// findings in tests/malformed/crashes/). Through the command line every file gives its documented exit
// code and one error line naming the file and what is wrong: never a crash, a hang or an output.
// In-process, the readers' from-memory entry points (what the fuzzers call) let only aobake::Error
// escape. The regression tests for what the fuzzers found are at the end, named after what they pin.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bake/runtime/errors.h"
#include "cli_runner.h"
#include "bake/runtime/exr_io.h"
#include "formats/file_util.h"
#include "formats/gltf_reader.h"
#include "bake/runtime/grid_file.h"
#include "bake/runtime/layout.h"

namespace fs = std::filesystem;
using namespace aobake;
using namespace aobake::test;
using nlohmann::json;

namespace {

const fs::path kCorpus = fs::path(AOBAKE_SOURCE_DIR) / "tests" / "malformed";
const fs::path kSeeds = fs::path(AOBAKE_SOURCE_DIR) / "tests" / "fuzz" / "corpus";

struct Case {
  std::string file;     // relative to tests/malformed
  std::string command;  // aobake arguments with {FILE}, {OUT}, {GRID_LAYOUT}
  int exit = 3;
  std::string message;  // a substring of the one error line
  std::string names;    // the file name that line must name
  bool reader = true;   // the reader's from-memory entry point itself refuses the file
};

// How gtest (and ctest's test list) shows a case: its file and command, not 144 bytes in hex.
void PrintTo(const Case& c, std::ostream* os) { *os << c.file << ": aobake " << c.command; }

std::vector<Case> loadCases() {
  std::vector<uint8_t> bytes = readFileBytes(kCorpus / "expected.json");
  json j = json::parse(bytes.begin(), bytes.end());
  std::vector<Case> out;
  for (const auto& c : j.at("cases"))
    out.push_back({c.at("file"), c.at("command"), c.at("exit"), c.at("message"), c.at("names"), c.at("reader")});
  return out;
}

const std::vector<Case>& cases() {
  static const std::vector<Case> c = loadCases();
  return c;
}

// A per-process copy of the corpus (layouts name ../baked/quad.bake.json, relative to themselves), with
// tests/malformed/valid/quad.gltf baked into baked/ when a case needs a baked block. Removed at exit.
class Work {
 public:
  static Work& get() {
    static Work w;
    return w;
  }
  const fs::path& dir() const { return dir_; }
  const fs::path& baked() {
    if (!bakedDone_) {
      RunResult r = runAobake("bake " + q(dir_ / "valid" / "quad.gltf") + " -o " + q(dir_ / "baked") +
                              " --resolution 16 --samples 4 --grid 3 --grid-samples 16 -q");
      if (r.code != 0) throw std::runtime_error("baking the valid quad failed: " + r.err);
      bakedDone_ = true;
    }
    return bakedDir_;
  }
  fs::path fresh(const std::string& tag) { return dir_ / ("run-" + std::to_string(counter_++) + "-" + tag); }
  ~Work() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

 private:
  Work() {
    dir_ = fs::temp_directory_path() / ("aobake-malformed-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    fs::copy(kCorpus, dir_, fs::copy_options::recursive);
    bakedDir_ = dir_ / "baked";
  }
  fs::path dir_, bakedDir_;
  bool bakedDone_ = false;
  int counter_ = 0;
};

void replaceAll(std::string& s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
}

// A layout whose one block is a copy of the baked quad with `grid` as its grid file.
fs::path gridLayout(const fs::path& grid) {
  Work& w = Work::get();
  const fs::path d = w.fresh("grid");
  fs::create_directories(d);
  fs::copy(w.baked(), d / "baked", fs::copy_options::recursive);
  fs::copy_file(grid, d / "baked" / grid.filename(), fs::copy_options::overwrite_existing);
  std::vector<uint8_t> bytes = readFileBytes(d / "baked" / "quad.bake.json");
  json report = json::parse(bytes.begin(), bytes.end());
  report["outputs"]["grid"] = pathString(grid.filename());
  writeTextAtomically(d / "baked" / "quad.bake.json", report.dump(1));
  json layout = {{"version", 1},
                 {"blocks", {{"quad", "baked/quad.bake.json"}}},
                 {"instances", json::array({{{"name", "q0"}, {"block", "quad"}}})}};
  writeTextAtomically(d / "level.json", layout.dump(1));
  return d / "level.json";
}

// runAobake (tests/cli_runner.h) with a time limit: a hang is a failure too (timeout's exit code 124;
// -k kills what ignores SIGTERM).
// The limit is generous: the worst case (node-dag-explosion.gltf, 2^20 node visits before the reader
// refuses it) takes 2 s in the Release build and 17 s under AddressSanitizer.
RunResult runWithTimeout(const std::string& args, int seconds = 60) {
  static int counter = 0;
  const fs::path dir = fs::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "-m" + std::to_string(counter++);
  const fs::path out = dir / ("aobake-run-" + tag + ".out"), err = dir / ("aobake-run-" + tag + ".err");
  const std::string cmd = "timeout -k 5 " + std::to_string(seconds) + " '" + std::string(AOBAKE_BINARY) + "' " +
                          args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = readAll(out);
  r.err = readAll(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

std::vector<std::string> nonEmptyLines(const std::string& s) {
  std::vector<std::string> out;
  size_t at = 0;
  while (at <= s.size()) {
    size_t nl = s.find('\n', at);
    std::string line = s.substr(at, nl == std::string::npos ? std::string::npos : nl - at);
    if (line.find_first_not_of(" \t\r") != std::string::npos) out.push_back(line);
    if (nl == std::string::npos) break;
    at = nl + 1;
  }
  return out;
}

std::string testName(const std::string& file, const std::string& command) {
  std::string n = file + "_" + command.substr(0, command.find(' '));
  if (command.find("{GRID_LAYOUT}") != std::string::npos) n += "_asgrid";
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

// What the reader's from-memory entry point does with a corpus file: nothing escapes but aobake::Error.
// Returns the message ("" when it read the file), or fails the test on anything else.
std::string readInProcess(const fs::path& file) {
  const std::string name = pathString(file);
  const std::string ext = file.extension().string();
  std::vector<uint8_t> bytes = readFileBytes(file);
  try {
    if (ext == ".gltf" || ext == ".glb") {
      loadGltfFromMemory(bytes, name, file.parent_path(), GltfLoadOptions{});
    } else if (ext == ".json") {
      parseLayout(std::string(bytes.begin(), bytes.end()), file);
    } else if (ext == ".exr") {
      gridFromExr(readExrFromMemory(bytes, name), name);
    } else {
      ADD_FAILURE() << name << ": no reader for this kind of file";
    }
  } catch (const InputError& e) {
    return e.what();
  } catch (const Error& e) {
    ADD_FAILURE() << name << ": an aobake::Error other than InputError (code " << int(e.code) << "): " << e.what();
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << name << ": a " << typeid(e).name() << " escaped the reader: " << e.what();
    return e.what();
  } catch (...) {
    ADD_FAILURE() << name << ": something other than a std::exception escaped the reader";
    return "?";
  }
  return "";
}

}  // namespace

TEST(Malformed, TheCorpusHasOverFiftyFilesCoveringEveryKind) {
  std::map<std::string, std::set<std::string>> kinds;
  for (const Case& c : cases()) kinds[c.file.substr(0, c.file.find('/'))].insert(c.file);
  size_t total = 0;
  for (const char* k : {"gltf", "glb", "layout", "grid"}) {
    EXPECT_GE(kinds[k].size(), 10u) << k;
    total += kinds[k].size();
  }
  EXPECT_GE(total, 50u);
  // Every file in the corpus folders is listed (none is silently skipped).
  for (const auto& k : kinds)
    for (const auto& e : fs::directory_iterator(kCorpus / k.first))
      EXPECT_TRUE(k.second.count(k.first + "/" + pathString(e.path().filename()))) << e.path() << " not in expected.json";
}

class MalformedCli : public ::testing::TestWithParam<Case> {};

TEST_P(MalformedCli, GivesItsExitCodeAndOneErrorLineAndWritesNothing) {
  const Case& c = GetParam();
  Work& w = Work::get();
  const fs::path file = w.dir() / c.file;
  const fs::path out = w.fresh("out");
  std::string args = c.command;
  if (args.find("{GRID_LAYOUT}") != std::string::npos) replaceAll(args, "{GRID_LAYOUT}", q(gridLayout(file)));
  if (c.file.rfind("layout/", 0) == 0) w.baked();  // the layouts name the baked quad
  replaceAll(args, "{FILE}", q(file));
  replaceAll(args, "{OUT}", q(out));
  RunResult r = runWithTimeout(args);
  ASSERT_NE(r.code, 124) << "hung (killed after 60 s): aobake " << args;
  ASSERT_LT(r.code, 128) << "crashed (signal " << r.code - 128 << "): aobake " << args << "\n" << r.err;
  EXPECT_EQ(r.code, c.exit) << "aobake " << args << "\n" << r.err;
  std::vector<std::string> lines = nonEmptyLines(r.err);
  ASSERT_EQ(lines.size(), 1u) << "aobake " << args << "\n" << r.err;
  EXPECT_EQ(lines[0].rfind("aobake: error: ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find(c.names), std::string::npos) << "the error does not name " << c.names << ":\n" << lines[0];
  EXPECT_NE(lines[0].find(c.message), std::string::npos) << "expected \"" << c.message << "\" in\n" << lines[0];
  EXPECT_EQ(r.out, "") << "aobake " << args;
  std::error_code ec;
  EXPECT_TRUE(!fs::exists(out, ec) || fs::is_empty(out, ec)) << "an output was written to " << out;
}

INSTANTIATE_TEST_SUITE_P(Corpus, MalformedCli, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return testName(i.param.file, i.param.command); });

class MalformedReader : public ::testing::TestWithParam<Case> {};

TEST_P(MalformedReader, OnlyInputErrorEscapesTheMemoryEntryPoint) {
  const Case& c = GetParam();
  const fs::path file = kCorpus / c.file;  // in place: glTF URIs resolve against the corpus folder
  std::string message = readInProcess(file);
  if (c.reader) {
    ASSERT_NE(message, "") << c.file << " was read without an error";
    EXPECT_NE(message.find(c.names), std::string::npos) << message;
    EXPECT_NE(message.find(c.message), std::string::npos) << "expected \"" << c.message << "\" in\n" << message;
  } else {
    EXPECT_EQ(message, "") << c.file << ": the reader should accept it (the failure comes later)";
  }
}

// Each file once (a grid file may appear under several commands).
std::vector<Case> readerCases() {
  std::vector<Case> out;
  std::set<std::string> seen;
  for (const Case& c : cases())
    if (seen.insert(c.file).second) out.push_back(c);
  return out;
}

INSTANTIATE_TEST_SUITE_P(Corpus, MalformedReader, ::testing::ValuesIn(readerCases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return testName(i.param.file, "reader"); });

// The valid files the corpus mutates, and the fuzzers' seeds, read without an error: a mutation then
// fails for its own reason.
TEST(Malformed, TheValidFilesAndTheFuzzSeedsRead) {
  GltfLoadResult g = loadGltf(kCorpus / "valid" / "quad.gltf");
  EXPECT_EQ(g.mesh.triangles.size(), 2u);
  EXPECT_EQ(loadGltf(kCorpus / "valid" / "quad.glb").mesh.triangles.size(), 2u);
  GridFile a = readGridFile(kCorpus / "valid" / "quad.grid.exr");
  GridFile b = readGridFile(kCorpus / "valid" / "quad-zip.grid.exr");
  EXPECT_EQ(a.grid.res, glm::ivec3(2, 2, 2));
  EXPECT_EQ(a.grid.A, b.grid.A);  // the generator's ZIP encoding decodes to the same values
  EXPECT_EQ(readLayout(kCorpus / "valid" / "level.json").instances.size(), 2u);
  size_t seeds = 0;
  for (const auto& e : fs::recursive_directory_iterator(kSeeds)) {
    if (!e.is_regular_file()) continue;
    ++seeds;
    EXPECT_LT(fs::file_size(e.path()), 20000u) << e.path();
    EXPECT_EQ(readInProcess(e.path()), "") << e.path();
  }
  EXPECT_GE(seeds, 10u);
}

// The from-memory entry points give what the file entry points give.
TEST(Malformed, MemoryEntryPointsReadLikeTheFileOnes) {
  for (const char* f : {"quad.gltf", "quad.glb"}) {
    const fs::path p = kSeeds / "gltf" / f;
    GltfLoadResult a = loadGltf(p), b = loadGltfFromMemory(readFileBytes(p), pathString(p), p.parent_path());
    EXPECT_EQ(a.mesh.positions, b.mesh.positions) << f;
    EXPECT_EQ(a.mesh.triangles, b.mesh.triangles) << f;
    EXPECT_EQ(a.files.size(), b.files.size() + 1) << "loadGltf lists the file itself first";
  }
  const fs::path exr = kSeeds / "grid" / "quad-zip.grid.exr";
  ExrImage a = readExr(exr), b = readExrFromMemory(readFileBytes(exr), pathString(exr));
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.channels, b.channels);
  EXPECT_EQ(a.planes, b.planes);
  EXPECT_EQ(a.attributes.size(), b.attributes.size());
  const fs::path lay = kSeeds / "layout" / "level.json";
  std::vector<uint8_t> text = readFileBytes(lay);
  Layout la = readLayout(lay), lb = parseLayout(std::string(text.begin(), text.end()), lay);
  ASSERT_EQ(la.instances.size(), lb.instances.size());
  for (size_t i = 0; i < la.instances.size(); ++i) EXPECT_EQ(la.instances[i].transform, lb.instances[i].transform);
  EXPECT_EQ(la.blocks, lb.blocks);
}

// Maps up to 16384^2 keep reading: the size check compares with the file's size (ZIP compresses a
// constant map about 1000:1, the check allows 16384:1), not with a fixed cap. An 8192 x 4096 constant map
// is a 128 MiB plane, past the 64 MiB that is always plausible, so the ratio decides; its file is 141 KB.
TEST(Malformed, LargeConstantMapsInSmallFilesStillRead) {
  const fs::path d = Work::get().fresh("bigmap");
  fs::create_directories(d);
  ExrImage img;
  img.width = 8192, img.height = 4096;
  img.channels = {"Y"};
  img.planes = {std::vector<float>(size_t(img.width) * img.height, 1.0f)};
  writeExr(d / "big.ao.exr", img);
  const uintmax_t bytes = fs::file_size(d / "big.ao.exr");
  std::printf("a constant 8192 x 4096 map: %ju bytes\n", bytes);
  // The plane is within the 16384:1 allowance with room to spare (measured: 141,333 bytes, 17x headroom).
  EXPECT_LT(uint64_t(img.width) * img.height * 4 * 8, uint64_t(bytes) * 16384);
  ExrImage back = readExr(d / "big.ao.exr");
  EXPECT_EQ(back.width, 8192);
  EXPECT_EQ(back.planes[0], img.planes[0]);
  // The same header claiming more pixels than the limits allow is refused before anything is allocated.
  ExrReadLimits small;
  small.maxPlaneBytes = 1 << 20;
  EXPECT_THROW(readExr(d / "big.ao.exr", small), InputError);
}

// --- Regression tests for what the fuzzers found (inputs in tests/malformed/crashes/ and grid/) ---

// fuzz_gltf: a number beyond double's range (1e+953) in a glTF's JSON made nlohmann throw out_of_range,
// which the reader did not catch (only parse_error): `aobake bake` exited 1, "internal error".
TEST(Malformed, JsonNumberOverflowInAGltfIsBadInput) {
  const fs::path f = kCorpus / "crashes" / "gltf-json-number-overflow.gltf";
  try {
    loadGltfFromMemory(readFileBytes(f), pathString(f), f.parent_path());
    FAIL() << "read without an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("number overflow"), std::string::npos) << e.what();
  }
  RunResult r = runWithTimeout("bake " + q(f) + " -o " + q(Work::get().fresh("overflow")));
  EXPECT_EQ(r.code, 3) << r.err;
}

// fuzz_grid (as a slow input, then pinned with this crafted file): OpenEXR reads a channel list up to
// its NUL whatever the attribute's size says, so a list shorter than its size made OpenEXR parse the
// rest of the value as another attribute, one claiming 2 GiB, which it allocated (3 s, 2 GiB of address
// space) before failing. The header walk now checks that the channel list takes exactly its size.
TEST(Malformed, ChannelListShorterThanItsSizeIsRefusedBeforeOpenExrReadsIt) {
  const fs::path f = kCorpus / "grid" / "chlist-size-lie.grid.exr";
  try {
    readExrFromMemory(readFileBytes(f), pathString(f));
    FAIL() << "read without an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("channels (chlist): the channel list ends 9 bytes before"), std::string::npos)
        << e.what();  // the header walk's own message: refused before OpenEXR parsed (and allocated) anything
  }
}

// Hand-written inputs run through fuzz_gltf (UBSan): indices inside extensions are generic JSON values
// to tinygltf, and the reader converted them with Value::GetNumberAsInt, which casts any double to int:
// an EXT_mesh_gpu_instancing accessor of 1e300 (undefined behaviour, then "accessor -2147483648 does
// not exist") and a KHR_texture_transform texCoord of 1e300. Now they are not indices: the first is
// refused by name, the second matches no UV set (the seed tests/fuzz/corpus/gltf/texcoord-1e300.gltf).
TEST(Malformed, ExtensionIndicesBeyondIntAreNotConverted) {
  const fs::path f = kCorpus / "gltf" / "instancing-accessor-1e300.gltf";
  try {
    loadGltf(f);
    FAIL() << "read without an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("EXT_mesh_gpu_instancing TRANSLATION: not an accessor index"), std::string::npos)
        << e.what();
  }
  // The quantized seed scales its UVs by 0.5 through KHR_texture_transform on TEXCOORD_0; with texCoord
  // 1e300 the transform reads no set, so the UVs are the file's.
  GltfLoadResult t = loadGltf(kSeeds / "gltf" / "quad-quantized.gltf");
  GltfLoadResult u = loadGltf(kSeeds / "gltf" / "texcoord-1e300.gltf");
  ASSERT_EQ(u.mesh.uvs.size(), 4u);
  EXPECT_NEAR(u.mesh.uvs[1].x, 230 / 255.0f, 1e-6f);
  EXPECT_NE(t.mesh.uvs[1], u.mesh.uvs[1]);
}
