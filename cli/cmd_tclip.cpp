// `aobake tclip -o tclip.exr`: the T_clip lookup table for engines (bake/tclip.h), with its error.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "bake/runtime/errors.h"
#include "bake/runtime/tclip.h"
#include "cli/commands.h"
#include "bake/runtime/exr_io.h"

namespace fs = std::filesystem;

namespace aobake::cli {
namespace {

struct TclipArgs {
  std::string out;
  int size = 64;
  std::string method = "closed";
  int points = 65536;
  bool json = false;
};

int runTclip(const TclipArgs& a, const Context& ctx) {
  if (a.size < 2 || a.size > 16384) throw UsageError("--size must be in 2..16384");
  if (a.points < 1 || a.points > (1 << 26)) throw UsageError("--points must be in 1..67108864");
  const bool numeric = a.method == "numeric";
  auto t0 = std::chrono::steady_clock::now();
  std::vector<float> table = tclipTable(a.size, numeric ? TclipMethod::Numeric : TclipMethod::Closed, a.points);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ExrImage img;
  img.width = img.height = a.size;
  img.channels = {"Y"};
  img.planes = {table};
  img.set("aobake:version", std::string(AOBAKE_VERSION));
  img.set("aobake:command", ctx.commandLine);
  img.set("aobake:content", std::string("T_clip(c, A): cosine-weighted occlusion of a cone of occluded directions clipped by the "
                                        "receiver's tangent plane (DESIGN.md 2)"));
  img.set("aobake:xAxis", std::string("c = cos beta = n.d, from -1 (x = 0) to 1 (x = size-1); texel centres on the end points"));
  img.set("aobake:yAxis", std::string("A = occluded fraction of the sphere, from 0 (y = 0, top row) to 1 (y = size-1); texel centres on the end points"));
  img.set("aobake:xRange", glm::vec3(-1, 1, 0));
  img.set("aobake:yRange", glm::vec3(0, 1, 0));
  img.set("aobake:method", a.method);
  if (numeric) img.set("aobake:points", a.points);
  double bilinear = tclipTableMaxError(table, a.size);
  img.set("aobake:bilinearMaxError", float(bilinear));
  writeExr(fs::u8path(a.out), img);

  nlohmann::json report = {{"file", a.out}, {"size", a.size}, {"method", a.method}, {"seconds", seconds},
                            {"bilinearMaxError", bilinear}};
  if (numeric) {
    report["points"] = a.points;
    report["numeric"] = nlohmann::json::array();
    for (int n = 256;; n *= 4) {
      int pts = std::min(n, a.points);
      auto s0 = std::chrono::steady_clock::now();
      double e = tclipNumericMaxError(pts, a.size);
      double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
      report["numeric"].push_back({{"points", pts}, {"maxError", e}, {"seconds", sec}});
      if (pts == a.points) break;
    }
  }
  if (a.json) {
    std::printf("%s\n", report.dump(2).c_str());
    return 0;
  }
  std::printf("wrote %s: %d x %d, method %s%s, %.3f s\n", a.out.c_str(), a.size, a.size, a.method.c_str(),
              numeric ? (" (" + std::to_string(a.points) + " points)").c_str() : "", seconds);
  std::printf("worst bilinear-interpolation error against the closed form: %.3e\n", bilinear);
  if (numeric) {
    std::printf("numeric method against the closed form (at the table's texel centres):\n");
    std::printf("  %10s  %12s  %10s\n", "points", "max error", "seconds");
    for (const auto& r : report["numeric"])
      std::printf("  %10d  %12.3e  %10.3f\n", r["points"].get<int>(), r["maxError"].get<double>(), r["seconds"].get<double>());
  }
  return 0;
}

}  // namespace

Runner addTclipCommand(CLI::App& app) {
  auto a = std::make_shared<TclipArgs>();
  CLI::App* c = app.add_subcommand("tclip", "Write the T_clip lookup table (float32 EXR) and report its error");
  c->footer("\nThe table: x = cos beta from -1 to 1, y = A from 0 to 1, texel centres on the end points; a shader samples\n"
            "it at u = ((c+1)/2*(size-1)+0.5)/size, v = (A*(size-1)+0.5)/size with bilinear filtering.\n\n"
            "Example:\n  aobake tclip -o tclip.exr --size 64\n  aobake tclip -o tclip_numeric.exr --method numeric --points 65536\n");
  c->add_option("-o,--output", a->out, "Output EXR")->required();
  c->add_option("--size", a->size, "Table width and height")->default_val(64);
  c->add_option("--method", a->method, "closed (the closed form) or numeric (the thesis's points on the sphere)")
      ->default_val("closed")
      ->check(CLI::IsMember({"closed", "numeric"}));
  c->add_option("--points", a->points, "Points on the sphere for --method numeric")->default_val(65536);
  c->add_flag("--json", a->json, "Print the report (file, size, method, seconds, bilinear error, numeric errors) as JSON");
  return [a](const Context& ctx) { return runTclip(*a, ctx); };
}

}  // namespace aobake::cli
