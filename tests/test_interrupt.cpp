// Interrupted runs (issue 8): SIGINT and SIGTERM stop a bake cleanly (exit 130, no temporary files left,
// earlier outputs intact); SIGKILL at any moment never leaves an incomplete output under its real name.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "bake/runtime/exr_io.h"
#include "formats/gltf_writer.h"
#include "formats/png_io.h"
#include "mesh_builders.h"

extern char** environ;

namespace fs = std::filesystem;
using namespace aobake;
using namespace aobake::test;

namespace {

pid_t spawnBake(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all = {AOBAKE_BINARY, "bake"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

// The exit code of a process that exited, or -signal for one a signal killed (so that a bake that died
// of SIGINT's default action is not mistaken for one that handled it and exited with 130).
int waitExit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

// A few blocks that take a second or two to bake.
std::vector<std::string> writeBlocks(const fs::path& d) {
  std::vector<std::string> files;
  for (int b = 0; b < 3; ++b) {
    BlockMesh m;
    addBox(m, {-1, 0, -1}, {1, 2, 1}, false);
    addQuad(m, {-3, 0, -3}, {0, 0, 6}, {6, 0, 0}, {0.0f, 0.0f, 0.01f, 0.01f});
    transformMesh(m, 1.0f + b);
    fs::path f = d / ("block" + std::to_string(b) + ".glb");
    writeGlb(f, m);
    files.push_back(f.string());
  }
  return files;
}

bool isTemporary(const fs::path& p) { return p.filename().string().find(".tmp") != std::string::npos; }

// Every output present under its real name is complete and valid.
void expectOutputsValid(const fs::path& dir) {
  if (!fs::exists(dir)) return;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (isTemporary(e.path())) continue;
    const std::string ext = e.path().extension().string();
    SCOPED_TRACE(e.path().filename().string());
    if (ext == ".exr") {
      ExrImage img;
      ASSERT_NO_THROW(img = readExr(e.path()));
      for (const auto& plane : img.planes)
        for (float v : plane) ASSERT_TRUE(std::isfinite(v));
    } else if (ext == ".png") {
      ASSERT_NO_THROW(readPng16Grey(e.path()));
    } else if (ext == ".json") {
      nlohmann::json j = nlohmann::json::parse(readAll(e.path()), nullptr, false);
      ASSERT_FALSE(j.is_discarded());
      // A report exists only once its block's outputs are complete.
      for (const auto& [k, f] : j["outputs"].items()) EXPECT_TRUE(fs::exists(dir / f.get<std::string>())) << f;
    }
  }
}

}  // namespace

TEST(Interrupt, SigintAndSigtermStopCleanlyAndKeepEarlierOutputs) {
  for (int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGTERM");
    fs::path d = scratchDir("interrupt-" + std::to_string(sig));
    std::vector<std::string> blocks = writeBlocks(d);
    // An earlier, complete bake.
    std::vector<std::string> args = blocks;
    args.insert(args.end(), {"-o", (d / "out").string(), "--resolution", "32", "--samples", "16", "--grid", "8", "--grid-samples", "64", "-q"});
    ASSERT_EQ(waitExit(spawnBake(args, d / "first.log")), 0);
    std::string before = readAll(d / "out" / "block0.ao.exr");
    // A long bake of the same blocks with other parameters, interrupted.
    args = blocks;
    args.insert(args.end(), {"-o", (d / "out").string(), "--resolution", "512", "--samples", "4096", "--grid", "64", "-q"});
    pid_t pid = spawnBake(args, d / "second.log");
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
    kill(pid, sig);
    auto t0 = std::chrono::steady_clock::now();
    int code = waitExit(pid);
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(code, 130) << readAll(d / "second.log");
    EXPECT_LT(seconds, 10.0);  // stops promptly
    for (const auto& e : fs::directory_iterator(d / "out")) EXPECT_FALSE(isTemporary(e.path())) << e.path();
    EXPECT_EQ(readAll(d / "out" / "block0.ao.exr"), before);  // not replaced by a half-done bake
    expectOutputsValid(d / "out");
  }
}

TEST(Interrupt, SigkillMidWriteNeverLeavesAnIncompleteOutput) {
  fs::path d = scratchDir("interrupt-kill");
  std::vector<std::string> blocks = writeBlocks(d);
  std::vector<std::string> args = blocks;
  args.insert(args.end(), {"-o", (d / "out").string(), "--resolution", "128", "--samples", "32", "--grid", "16",
                           "--grid-samples", "256", "--error-map", "--force", "-q"});
  // How long a whole run takes, to spread the kills over it.
  auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(waitExit(spawnBake(args, d / "full.log")), 0);
  double full = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (int k = 0; k < 20; ++k) {
    pid_t pid = spawnBake(args, d / "kill.log");
    std::this_thread::sleep_for(std::chrono::microseconds(int64_t(1e6 * full * (k + 0.5) / 20.0)));
    kill(pid, SIGKILL);
    waitExit(pid);
    SCOPED_TRACE("kill " + std::to_string(k));
    expectOutputsValid(d / "out");
  }
  // The next run cleans up the temporaries the killed ones could not.
  ASSERT_EQ(waitExit(spawnBake(args, d / "last.log")), 0);
  for (const auto& e : fs::directory_iterator(d / "out")) EXPECT_FALSE(isTemporary(e.path())) << e.path();
  std::printf("kill test: a full run takes %.2f s; 20 kills spread over it\n", full);
}
