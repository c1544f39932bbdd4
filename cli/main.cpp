// aobake: the command line. Thin: parse options (CLI11), call the library, print, map errors to exit
// codes. Everything is caught once here.
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#ifdef AOBAKE_WITH_JEMALLOC
#include <jemalloc/jemalloc.h>

// jemalloc reads this when it starts, before main (its MALLOC_CONF environment variable, read after,
// overrides it): transparent huge pages for its memory and its own metadata (cli/CMakeLists.txt;
// docs/evaluation.md measures the page faults and seconds it saves).
extern "C" {
const char* malloc_conf = "thp:always,metadata_thp:always";
}

namespace {

// jemalloc maps its memory in growing steps, and a range of 2 MiB that one small early allocation has
// touched is then faulted in 4 KiB pages for good: a bake's arrays of one or a few MiB (the decoded mesh,
// the texels, the maps) mostly landed in such ranges. 64 MiB of 2 MiB-aligned blocks, allocated and freed
// untouched before anything else, give jemalloc one large range to hand out from, whose 2 MiB pieces
// are faulted whole (the heightfield at 256 x 256, 16 samples: 1,160 page faults -> 650, 0.178 -> 0.171 s;
// kit stairs.glb 2,797 -> 1,485). Address space only: nothing is touched.
void reserveHugePageRanges() {
  void* blocks[16];
  for (void*& b : blocks) b = aligned_alloc(size_t(2) << 20, size_t(4) << 20);
  for (void* b : blocks) std::free(b);
}

}  // namespace
#endif

#include <tbb/global_control.h>

#include "bake/runtime/errors.h"
#include "bake/runtime/progress.h"
#include "cli/commands.h"
#include "cli/exr_deflate.h"
#include "cli/thread_pinning.h"
#include "formats/file_util.h"

namespace {

std::unique_ptr<tbb::global_control> gThreads;

extern "C" void onSignal(int sig) {
  // A second signal stops at once; the first asks the running job to stop at its next check.
  if (aobake::interruptFlag().exchange(true)) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}

const char* kExitCodes =
    "Exit codes:\n"
    "  0    success (also when every output was already up to date)\n"
    "  1    internal error (a bug: please report it)\n"
    "  2    usage error (bad command line)\n"
    "  3    bad input (a file or parameter that cannot be used; the message names file and element)\n"
    "  4    output failure (an output could not be written)\n"
    "  130  interrupted (SIGINT/SIGTERM): finished outputs kept, no temporary files left\n";

// For --version: which allocator the process runs on. jemalloc replaces malloc only when its library
// comes before the C library's in the link, so this checks that a malloc went through it.
std::string allocatorDescription() {
#ifdef AOBAKE_WITH_JEMALLOC
  const char* version = "?";
  size_t len = sizeof(version);
  mallctl("version", &version, &len, nullptr, 0);
  std::string s = "jemalloc " + std::string(version).substr(0, std::string(version).find('-'));
  // The thread's allocation counter (a jemalloc built without statistics has none).
  uint64_t before = 0, after = 0;
  len = sizeof(before);
  if (mallctl("thread.allocated", &before, &len, nullptr, 0) == 0) {
    void* volatile p = std::malloc(1 << 20);  // volatile: a malloc and free in sight may be left out
    len = sizeof(after);
    mallctl("thread.allocated", &after, &len, nullptr, 0);
    std::free(p);
    if (after - before < (1 << 20)) return s + " linked, but malloc is the C library's";
  }
  const char* thp = "?";
  len = sizeof(thp);
  mallctl("opt.thp", &thp, &len, nullptr, 0);
  return s + ", transparent huge pages: " + thp;
#else
  return "the default malloc (no allocator linked in)";
#endif
}

}  // namespace

namespace aobake::cli {

float parseDistance(const std::string& s) {
  std::string l;
  for (char c : s) l += char(std::tolower(static_cast<unsigned char>(c)));
  if (l == "inf" || l == "infinity") return INFINITY;
  try {
    size_t pos = 0;
    double d = std::stod(s, &pos);
    if (pos == s.size() && d > 0 && std::isfinite(d)) return float(d);
  } catch (...) {
  }
  throw UsageError("--distance: expected a positive number or inf, got \"" + s + "\"");
}

void setThreads(int threads) {
  if (threads < 0) throw UsageError("--threads must be >= 0 (0 = all cores)");
  if (threads > 0) gThreads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, size_t(threads));
  pinThreadsToCpus(threads);
}

}  // namespace aobake::cli

int main(int argc, char** argv) {
#ifdef AOBAKE_WITH_JEMALLOC
  reserveHugePageRanges();
#endif
  using namespace aobake;
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);

  cli::Context ctx;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    // The command recorded in outputs leaves out --shard I/N: a shard's outputs are those of the whole
    // run (README, Baking on a farm), byte for byte.
    if (a == "--shard" && i + 1 < argc) {
      ++i;
      continue;
    }
    if (a.rfind("--shard=", 0) == 0) continue;
    bool quote = a.empty() || a.find_first_of(" \t\"'\\$") != std::string::npos;
    ctx.commandLine += (i ? " " : "") + (quote ? "'" + a + "'" : a);
  }

  CLI::App app{"aobake " AOBAKE_VERSION ": ambient-occlusion baking for modular game content.\n"
               "Bakes AO maps and AO grids for glTF building blocks and composites them into levels."};
  app.footer(std::string("\nRun 'aobake help COMMAND' or 'aobake COMMAND --help' for a command's options.\n") + kExitCodes);
  app.require_subcommand(1);
  app.set_version_flag("--version", [] {
    return std::string("aobake " AOBAKE_VERSION "\nallocator: ") + allocatorDescription() + "\n" + cli::threadPinningDescription() +
           "\nEXR deflate: " + cli::exrDeflateDescription();
  });

  std::vector<std::pair<CLI::App*, cli::Runner>> commands;
  auto add = [&](cli::Runner (*fn)(CLI::App&)) {
    size_t before = app.get_subcommands({}).size();
    cli::Runner r = fn(app);
    auto subs = app.get_subcommands({});
    commands.emplace_back(subs[before], std::move(r));
  };
  add(&cli::addBakeCommand);
  add(&cli::addAssembleCommand);
  add(&cli::addReferenceCommand);
  add(&cli::addCompareCommand);
  add(&cli::addPreviewCommand);
  add(&cli::addTclipCommand);
  add(&cli::addInspectCommand);
  add(&cli::addUnwrapCommand);

  std::string helpTopic;
  CLI::App* help = app.add_subcommand("help", "Show the help of a command");
  help->add_option("command", helpTopic, "The command");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // An unknown first word: name it and the commands, rather than CLI11's "A subcommand is required".
    std::string names;
    bool known = argc > 1 && std::string(argv[1]) == "help";
    for (auto& [sub, _] : commands) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      known |= argc > 1 && sub->get_name() == argv[1];
    }
    if (argc > 1 && argv[1][0] != '-' && !known) {
      std::fprintf(stderr, "aobake: unknown command \"%s\" (the commands: %s, help)\n", argv[1], names.c_str());
      return int(ExitCode::Usage);
    }
    app.exit(e);
    return int(ExitCode::Usage);
  }

  if (help->parsed()) {
    for (auto& [sub, _] : commands)
      if (sub->get_name() == helpTopic) {
        std::fputs(sub->help().c_str(), stdout);
        return 0;
      }
    if (!helpTopic.empty()) {
      std::fprintf(stderr, "aobake: unknown command \"%s\"\n", helpTopic.c_str());
      return int(ExitCode::Usage);
    }
    std::fputs(app.help().c_str(), stdout);
    return 0;
  }

  try {
    for (auto& [sub, run] : commands)
      if (sub->parsed()) return run(ctx);
  } catch (const Error& e) {
    removePendingTemporaries();
    std::fprintf(stderr, "aobake: %s%s\n", e.code == ExitCode::Interrupted ? "" : "error: ", e.what());
    return int(e.code);
  } catch (const std::bad_alloc&) {
    removePendingTemporaries();
    std::fprintf(stderr, "aobake: error: out of memory\n");
    return int(ExitCode::BadInput);
  } catch (const std::exception& e) {
    removePendingTemporaries();
    std::fprintf(stderr, "aobake: internal error: %s\n", e.what());
    return int(ExitCode::Failure);
  }
  return int(ExitCode::Usage);
}
