// `aobake unwrap IN -o OUT.glb`: lightmap UVs for a block whose own UVs cannot carry an AO map
// (bake/uv_unwrap.h), written as a new TEXCOORD set into a copy of the block; prints the quality report.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "bake/runtime/errors.h"
#include "bake/uv/uv_unwrap.h"
#include "cli/commands.h"
#include "formats/file_util.h"
#include "formats/level_gltf.h"

namespace fs = std::filesystem;

namespace aobake::cli {
namespace {

struct UnwrapArgs {
  std::string input, output;
  UnwrapOptions opt;
  bool json = false, quiet = false;
};

int runUnwrap(const UnwrapArgs& a, const Context&) {
  if (a.opt.resolution < 8 || a.opt.resolution > 16384) throw UsageError("--resolution must be in 8..16384");
  if (a.opt.gutter != -1 && (a.opt.gutter < 0 || 4 * a.opt.gutter >= a.opt.resolution))
    throw UsageError("--gutter must be >= 0 and less than a quarter of --resolution");
  if (!(a.opt.chartAngleDegrees > 0 && a.opt.chartAngleDegrees < 90)) throw UsageError("--angle must be in (0, 90)");
  if (a.opt.uvOut < -1) throw UsageError("--uv-out must be >= 0");
  fs::path out = fs::u8path(a.output);
  if (!isGlbTarget(out)) throw UsageError("-o must name a .glb file (the copy is always written as GLB)");
  UnwrapResult r = unwrapGltf(fs::u8path(a.input), out, a.opt);
  if (a.json) {
    std::printf("%s\n", unwrapReportJson(r.report).c_str());
  } else if (!a.quiet) {
    for (const auto& w : r.report.warnings) std::fprintf(stderr, "aobake: warning: %s\n", w.c_str());
    std::printf("%s -> %s\n%s", a.input.c_str(), pathString(out).c_str(), unwrapReportText(r.report).c_str());
  }
  return 0;
}

}  // namespace

Runner addUnwrapCommand(CLI::App& app) {
  auto a = std::make_shared<UnwrapArgs>();
  UnwrapOptions d;
  CLI::App* c = app.add_subcommand("unwrap", "Generate lightmap UVs (a new TEXCOORD set) for a block whose UVs cannot carry an AO map");
  c->footer("\nCharts: planar regions (by normal and connectivity) projected onto their plane, curved ones flattened\n"
            "with LSCM; uniform texel density; packed with at least 2G+1 texels between charts at the given\n"
            "resolution. The copy keeps every original attribute, material, node and extension. Bake it with\n"
            "'aobake bake OUT.glb --uv N' (N = the set printed), or let 'aobake bake --unwrap' do both.\n\n"
            "Example:\n  aobake unwrap wall.glb -o wall.unwrapped.glb --resolution 512\n"
            "  aobake bake wall.unwrapped.glb -o baked --uv 1\n");
  c->add_option("input", a->input, "glTF building block (.gltf or .glb)")->required();
  c->add_option("-o,--output", a->output, "The copy with the new UV set (.glb)")->required();
  c->add_option("--resolution", a->opt.resolution, "Map width and height the layout is made for (texels)")->default_val(d.resolution);
  c->add_option("--gutter", a->opt.gutter, "Gutter G in texels; charts are >= 2G+1 apart (default: resolution/128, at least 2)");
  c->add_option("--uv-out", a->opt.uvOut, "TEXCOORD_n to write (default: the first free set)");
  c->add_option("--angle", a->opt.chartAngleDegrees, "Chart growth: max angle (degrees) between a face and its chart's average normal")
      ->default_val(d.chartAngleDegrees);
  c->add_flag("--allow-external", a->opt.allowExternal, "Read glTF buffers outside the asset's folder");
  c->add_option("--ignore-extension", a->opt.ignoreExtensions, "Load a block although it requires this glTF extension (repeatable): for extensions that do not change geometry")
      ->allow_extra_args(false);
  c->add_flag("--json", a->json, "Print the quality report as JSON on stdout");
  c->add_flag("-q,--quiet", a->quiet, "Print errors only");
  return [a](const Context& ctx) { return runUnwrap(*a, ctx); };
}

}  // namespace aobake::cli
