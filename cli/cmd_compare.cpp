// `aobake compare A B`: error figures between two maps or two manifests (bake/compare_outputs.h).
#include <cstdio>
#include <filesystem>

#include "bake/pipeline/compare_outputs.h"
#include "cli/commands.h"

namespace fs = std::filesystem;

namespace aobake::cli {
namespace {

struct CompareArgs {
  std::string a, b, heatmap, mask, hiddenMask;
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
  o.hidden = fs::u8path(a.hiddenMask);
  nlohmann::json r = compareOutputs(fs::u8path(a.a), fs::u8path(a.b), o);
  if (a.json) {
    std::printf("%s\n", r.dump(2).c_str());
    return 0;
  }
  std::printf("%-28s %9s %9s %9s %9s %9s %8s %8s %8s\n", "", "texels", "RMS", "mean", "max", "p99", ">0.01", ">0.05", ">0.1");
  if (r.contains("instances"))
    for (const auto& s : r["instances"]) printStats(s["name"].get<std::string>().substr(0, 28).c_str(), s);
  printStats("overall, visible texels", r["overall"]);
  printStats("overall, all texels", r["all"]);
  std::printf("hidden texels left out of the visible figures: %zu", r["hiddenTexels"].get<size_t>());
  if (r.contains("belowTexels")) std::printf(", below --hidden-below: %zu", r["belowTexels"].get<size_t>());
  std::printf("\n");
  if (r.contains("mask")) std::printf("coverage: %s\n", r["mask"].get<std::string>().c_str());
  if (r.contains("hiddenMask")) std::printf("hidden mask: %s\n", r["hiddenMask"].get<std::string>().c_str());
  if (r.contains("hiddenMasks"))
    std::printf("hidden masks: %zu of %zu instances of B\n", r["hiddenMasks"].get<size_t>(), r["instances"].size());
  if (r.contains("heatmap")) std::printf("heat map: %s\n", r["heatmap"].get<std::string>().c_str());
  return 0;
}

}  // namespace

Runner addCompareCommand(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* c = app.add_subcommand("compare", "Error figures between two AO maps or two manifests");
  c->footer("\nRMS, mean (A - B), max |A - B|, 99th percentile, fractions above 0.01 / 0.05 / 0.1, over the visible texels\n"
            "(the headline: covered, and not hidden in B's mask) and over all covered texels. B's hidden mask is the one\n"
            "'aobake reference' writes beside its maps (INSTANCE.hidden.exr: faces in contact with another instance or\n"
            "enclosed, which no camera sees); without one every covered texel is visible. --hidden-below V also leaves\n"
            "out of the visible figures the texels where B is below V.\n"
            "Manifests are matched by instance name (per instance and overall).\n\n"
            "Example:\n  aobake compare out/dungeon/manifest.json out/dungeon_ref/manifest.json --heatmap out/dungeon_error.png\n");
  c->add_option("a", a->a, "A map (.exr) or manifest (.json)")->required();
  c->add_option("b", a->b, "B map (.exr) or manifest (.json)")->required();
  c->add_option("--heatmap", a->heatmap, "Write a heat map of |A - B| with a legend (PNG)");
  c->add_option("--heat-scale", a->scale, "|A - B| drawn white at and above this")->default_val(0.1);
  c->add_option("--mask", a->mask, "For maps: a position or normal map whose A channel is the coverage (default: NAME.position.exr beside A)");
  c->add_option("--hidden-below", a->hidden,
                "Also leave out of the visible figures the texels where B (the truth) is below this value");
  c->add_option("--hidden", a->hiddenMask, "For maps: B's hidden mask (default: NAME.hidden.exr beside B = NAME.ao.exr)");
  c->add_flag("--json", a->json, "Print the figures as JSON");
  return [a](const Context&) { return runCompare(*a); };
}

}  // namespace aobake::cli
