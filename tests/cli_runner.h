// Runs the aobake executable for end-to-end tests: exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace aobake::test {

struct RunResult {
  int code = -1;
  std::string out, err;
};

inline std::string readAll(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// args: the command line after "aobake", already shell-quoted where needed; env: NAME=VALUE assignments
// for its environment, likewise.
inline RunResult runAobake(const std::string& args, const std::string& env = "") {
  static int counter = 0;
  auto dir = std::filesystem::temp_directory_path();
  std::string tag = std::to_string(::getpid()) + "-" + std::to_string(counter++);
  auto out = dir / ("aobake-run-" + tag + ".out"), err = dir / ("aobake-run-" + tag + ".err");
  std::string cmd = env + (env.empty() ? "'" : " '") + AOBAKE_BINARY + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = readAll(out);
  r.err = readAll(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

inline std::string q(const std::filesystem::path& p) {
  std::string s = "'";  // appended, not "'" + ...: GCC 12 warns falsely (-Wrestrict) on that form
  s += p.string();
  s += "'";
  return s;
}

}  // namespace aobake::test
