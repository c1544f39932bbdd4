// `aobake preview INPUT -o OUT.png`: a rendered picture of baked AO (bake/preview_render.h).
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "bake/errors.h"
#include "bake/preview_render.h"
#include "cli/commands.h"
#include "cli/terminal.h"
#include "formats/file_util.h"
#include "formats/png_io.h"

namespace fs = std::filesystem;

namespace aobake::cli {
namespace {

struct PreviewArgs {
  std::string input, output, size = "1280x720", camera, compare, maps;
  double heatScale = 0.1;
  int supersample = 2, threads = 0;
  bool aoOnly = false, noShadows = false, quiet = false;
};

// A whole string as a finite double, or nothing.
bool parseNumber(const std::string& s, double& out) {
  try {
    size_t pos = 0;
    out = std::stod(s, &pos);
    return pos == s.size() && std::isfinite(out);
  } catch (...) {
    return false;
  }
}

void parseSize(const std::string& s, int& w, int& h) {
  const size_t x = s.find_first_of("xX");
  double a = 0, b = 0;
  if (x == std::string::npos || !parseNumber(s.substr(0, x), a) || !parseNumber(s.substr(x + 1), b) || a != std::floor(a) ||
      b != std::floor(b) || a < 1 || b < 1 || a > 16384 || b > 16384)
    throw UsageError("--size: expected WIDTHxHEIGHT in pixels (1..16384 each), e.g. 1280x720, got \"" + s + "\"");
  w = int(a), h = int(b);
}

PreviewCamera parseCamera(const std::string& s) {
  std::vector<double> v;
  size_t start = 0;
  while (true) {
    size_t comma = s.find(',', start);
    double d;
    if (!parseNumber(s.substr(start, comma == std::string::npos ? std::string::npos : comma - start), d)) break;
    v.push_back(d);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  const std::string form = "expected EX,EY,EZ,TX,TY,TZ,FOV (eye, target in metres, vertical field of view in degrees)";
  if (v.size() != 7 || std::count(s.begin(), s.end(), ',') != 6) throw UsageError("--camera: " + form + ", got \"" + s + "\"");
  PreviewCamera c;
  c.eye = {v[0], v[1], v[2]};
  c.target = {v[3], v[4], v[5]};
  c.fovY = v[6];
  if (!(c.fovY > 0 && c.fovY < 180)) throw UsageError("--camera: the field of view must lie in (0, 180) degrees, got " + s);
  if (c.eye == c.target) throw UsageError("--camera: the eye and the target are the same point");
  return c;
}

// A panel's label: the input's folder and name (manifests are all called manifest.json).
std::string label(const std::string& input) {
  const fs::path p = fs::u8path(input);
  const fs::path parent = p.parent_path().filename();
  return pathString(parent.empty() ? p.filename() : parent / p.filename());
}

int runPreview(const PreviewArgs& a, const Context&) {
  setThreads(a.threads);
  PreviewOptions opt;
  parseSize(a.size, opt.width, opt.height);
  if (!a.camera.empty()) opt.camera = parseCamera(a.camera);
  if (a.supersample < 1 || a.supersample > 8) throw UsageError("--ss must be 1..8");
  if (!(a.heatScale > 0) || !std::isfinite(a.heatScale)) throw UsageError("--heat-scale must be a positive number");
  opt.supersample = a.supersample;
  opt.aoOnly = a.aoOnly;
  opt.sunShadows = !a.noShadows;
  Terminal term(a.quiet);
  LogFn log = [&](const std::string& l) { term.warn(l); };
  const auto t0 = std::chrono::steady_clock::now();

  PreviewLoadOptions lo;
  lo.mapsDir = fs::u8path(a.maps);
  PreviewScene scene = loadPreviewScene(fs::u8path(a.input), lo, log);
  PreviewScene other;
  const bool compare = !a.compare.empty();
  if (compare) {
    other = loadPreviewScene(fs::u8path(a.compare), lo, log);
    if (!opt.camera) {
      // One automatic camera that frames both scenes.
      std::vector<glm::dvec3> points = sceneCorners(scene), more = sceneCorners(other);
      points.insert(points.end(), more.begin(), more.end());
      opt.camera = automaticCamera(points, double(opt.width) / opt.height, opt.autoFovY);
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  PreviewImage img = renderPreview(scene, opt, compare, term.progress("preview"));
  term.endProgress();
  const fs::path out = fs::u8path(a.output);
  std::error_code ec;
  if (out.has_parent_path()) fs::create_directories(out.parent_path(), ec);
  char line[512];
  if (compare) {
    PreviewImage right = renderPreview(other, opt, true, term.progress("preview"));
    term.endProgress();
    ComparisonImage c = composeComparison(img, right, a.heatScale, label(a.input), label(a.compare));
    writePng8Rgb(out, c.width, c.height, c.rgb);
    std::snprintf(line, sizeof line, "difference: max %.4g (white at >= %.3g)", c.maxDifference, a.heatScale);
    std::string msg = line;
    if (c.mismatchedPixels) msg += ", " + std::to_string(c.mismatchedPixels) + " pixels where the geometry differs (magenta)";
    term.info(msg);
  } else {
    writePng8Rgb(out, img.width, img.height, img.rgb);
  }
  const auto t2 = std::chrono::steady_clock::now();
  term.info("camera: " + formatCamera(img.camera) + "   (pass it as --camera to render the same view)");
  std::snprintf(line, sizeof line, "preview: %s, %d x %d, %zu instances, %.1f%% of pixels on geometry, read %.2f s, render and write %.2f s",
                pathString(out).c_str(), opt.width, opt.height, scene.instances.size(),
                100.0 * double(img.hitPixels) / (double(img.width) * img.height),
                std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count());
  term.info(line);
  return 0;
}

}  // namespace

Runner addPreviewCommand(CLI::App& app) {
  auto a = std::make_shared<PreviewArgs>();
  CLI::App* c = app.add_subcommand("preview", "Render a picture of a layout, manifest or block with its baked AO");
  c->footer("\nINPUT: a layout (each instance with its block's own map), a manifest of assemble or reference (each instance\n"
            "with its map), a NAME.bake.json, or a block NAME.glb/.gltf (its map: --maps DIR, else NAME.bake.json beside\n"
            "it, else out/kit/NAME.bake.json; none found: V = 1 with a warning).\n"
            "Shading: albedo 0.7 x (V x sky/ground hemisphere light + sun x max(0, n.l), shadowed), sRGB. Without --camera\n"
            "a three-quarter view (azimuth 45, elevation 35 degrees) frames the scene; the camera used is printed.\n"
            "--compare draws [INPUT | MANIFEST2 | heat map of |V1 - V2|] with the same camera.\n\n"
            "Example:\n  aobake preview out/dungeon/manifest.json -o dungeon.png --compare out/dungeon_ref/manifest.json\n");
  c->add_option("input", a->input, "Layout, manifest, NAME.bake.json or block (.glb, .gltf)")->required();
  c->add_option("-o,--output", a->output, "Output picture (PNG, 8-bit sRGB)")->required();
  c->add_option("--size", a->size, "Picture size WIDTHxHEIGHT in pixels")->default_val("1280x720");
  c->add_option("--camera", a->camera, "EX,EY,EZ,TX,TY,TZ,FOV: eye and target (world, metres), vertical field of view (degrees)");
  c->add_flag("--ao-only", a->aoOnly, "Draw V itself as grey instead of the lit picture");
  c->add_option("--compare", a->compare, "A second input (e.g. the reference manifest) drawn beside, with the difference");
  c->add_option("--heat-scale", a->heatScale, "With --compare: |V1 - V2| drawn white at and above this")->default_val(0.1);
  c->add_option("--maps", a->maps, "For a .glb/.gltf input: the folder with its NAME.bake.json or NAME.ao.exr");
  c->add_option("--ss", a->supersample, "K x K rays per pixel")->default_val(2);
  c->add_flag("--no-shadows", a->noShadows, "No shadow rays for the sun");
  c->add_option("--threads", a->threads, "Worker threads (0 = all cores)")->default_val(0);
  c->add_flag("-q,--quiet", a->quiet, "Print errors only");
  return [a](const Context& ctx) { return runPreview(*a, ctx); };
}

}  // namespace aobake::cli
