// `aobake compare A B`: error figures between two maps or two manifests (bake/compare_outputs.h).
#include <cstdio>
#include <filesystem>

#include "bake/compare_outputs.h"
#include "cli/commands.h"

namespace fs = std::filesystem;

namespace aobake::cli {
namespace {

struct CompareArgs {
  std::string a, b, heatmap, mask;
  double scale = 0.1, hidden = -1;
  bool json = false;
};

void printStats(const char* label, const nlohmann::json& s) {
  std::printf("%-28s %9zu %9.5f %+9.5f %9.5f %9.5f %8.4f %8.4f %8.4f\n", label, s["texels"].get<size_t>(), s["rms"].get<double>(),
              s["mean"].get<double>(), s["maxAbs"].get<double>(), s["p99"].get<double>(), s["above0.01"].get<double>(),
              s["above0.05"].get<double>(), s["above0.1"].get<double>());
}

int runCompare(const CompareArgs& a) {
  CompareOptions o;
  o.heatmap = fs::u8path(a.heatmap);
  o.mask = fs::u8path(a.mask);
  o.heatScale = a.scale;
  o.hiddenBelow = a.hidden;
  nlohmann::json r = compareOutputs(fs::u8path(a.a), fs::u8path(a.b), o);
  if (a.json) {
    std::printf("%s\n", r.dump(2).c_str());
    return 0;
  }
  std::printf("%-28s %9s %9s %9s %9s %9s %8s %8s %8s\n", "", "texels", "RMS", "mean", "max", "p99", ">0.01", ">0.05", ">0.1");
  if (r.contains("instances"))
    for (const auto& s : r["instances"]) printStats(s["name"].get<std::string>().substr(0, 28).c_str(), s);
  printStats("overall", r["overall"]);
  if (r.contains("mask")) std::printf("coverage: %s\n", r["mask"].get<std::string>().c_str());
  if (r.contains("heatmap")) std::printf("heat map: %s\n", r["heatmap"].get<std::string>().c_str());
  return 0;
}

}  // namespace

Runner addCompareCommand(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* c = app.add_subcommand("compare", "Error figures between two AO maps or two manifests");
  c->footer("\nOver covered texels: RMS, mean (A - B), max |A - B|, 99th percentile, fractions above 0.01 / 0.05 / 0.1.\n"
            "Manifests are matched by instance name (per instance and overall).\n\n"
            "Example:\n  aobake compare out/dungeon/manifest.json out/dungeon_ref/manifest.json --heatmap out/dungeon_error.png\n");
  c->add_option("a", a->a, "A map (.exr) or manifest (.json)")->required();
  c->add_option("b", a->b, "B map (.exr) or manifest (.json)")->required();
  c->add_option("--heatmap", a->heatmap, "Write a heat map of |A - B| with a legend (PNG)");
  c->add_option("--heat-scale", a->scale, "|A - B| drawn white at and above this")->default_val(0.1);
  c->add_option("--mask", a->mask, "For maps: a position or normal map whose A channel is the coverage (default: NAME.position.exr beside A)");
  c->add_option("--hidden-below", a->hidden,
                "Leave out texels where B (the truth) is below this value: faces pressed against other geometry");
  c->add_flag("--json", a->json, "Print the figures as JSON");
  return [a](const Context&) { return runCompare(*a); };
}

}  // namespace aobake::cli
