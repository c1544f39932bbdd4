// The subcommands of `aobake`: each registers its options on a CLI11 subcommand and returns a runner
// that calls the library and maps the outcome to an exit code (README "Exit codes").
#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace aobake::cli {

struct Context {
  std::string commandLine;  // the full command line, recorded in outputs
};

using Runner = std::function<int(const Context&)>;

Runner addBakeCommand(CLI::App& app);
Runner addInspectCommand(CLI::App& app);
Runner addTclipCommand(CLI::App& app);
Runner addAssembleCommand(CLI::App& app);
Runner addReferenceCommand(CLI::App& app);
Runner addCompareCommand(CLI::App& app);
Runner addUnwrapCommand(CLI::App& app);
Runner addPreviewCommand(CLI::App& app);

// "inf" (any case) or a positive number.
float parseDistance(const std::string& s);
// Applies --threads (0 = all cores) for the rest of the process.
void setThreads(int threads);

}  // namespace aobake::cli
