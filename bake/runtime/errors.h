// Failure classes and the exit codes they map to (README "Exit codes"). Library code throws these;
// the command line catches them once in main and returns the code.
#pragma once

#include <stdexcept>
#include <string>

namespace aobake {

enum class ExitCode : int {
  Ok = 0,
  Failure = 1,        // an internal error (a bug): please report it
  Usage = 2,          // bad command line
  BadInput = 3,       // an input file or parameter cannot be used (file and element named)
  OutputFailure = 4,  // an output could not be written (disk full, permissions)
  Interrupted = 130,  // stopped by SIGINT/SIGTERM; earlier outputs intact, no temporary files left
};

struct Error : std::runtime_error {
  ExitCode code;
  Error(ExitCode c, const std::string& what) : std::runtime_error(what), code(c) {}
};
struct UsageError : Error {
  explicit UsageError(const std::string& w) : Error(ExitCode::Usage, w) {}
};
struct InputError : Error {
  explicit InputError(const std::string& w) : Error(ExitCode::BadInput, w) {}
};
struct OutputError : Error {
  explicit OutputError(const std::string& w) : Error(ExitCode::OutputFailure, w) {}
};
struct InterruptedError : Error {
  InterruptedError() : Error(ExitCode::Interrupted, "interrupted") {}
};

}  // namespace aobake
