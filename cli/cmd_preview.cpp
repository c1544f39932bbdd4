// `aobake preview INPUT -o OUT.png`: a rendered picture of baked AO (bake/preview_render.h).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

#include <nlohmann/json.hpp>

#include "bake/runtime/errors.h"
#include "bake/pipeline/preview_cameras.h"
#include "bake/pipeline/preview_render.h"
#include "cli/commands.h"
#include "cli/terminal.h"
#include "formats/file_util.h"
#include "formats/png_io.h"

namespace fs = std::filesystem;

namespace aobake::cli {
namespace {

struct PreviewArgs {
  std::string input, output, size = "1280x720", camera, compare, maps, view;
  double heatScale = 0.1;
  int supersample = 2, threads = 0;
  bool aoOnly = false, noShadows = false, quiet = false, views = false, json = false;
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

// "se, sw, nw, ne, top, eye".
std::string joinNames() {
  std::string s;
  for (const std::string& n : previewViewNames()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// A panel's label: the input's folder and name (manifests are all called manifest.json).
std::string label(const std::string& input) {
  const fs::path p = fs::u8path(input);
  const fs::path parent = p.parent_path().filename();
  return pathString(parent.empty() ? p.filename() : parent / p.filename());
}

// One picture to render: a named view (or "camera" for --camera) and where it goes.
struct Shot {
  std::string name;
  PreviewCamera camera;
  fs::path output;
};

// A figure for a message: 4 significant digits, as the README quotes them.
std::string fig(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// The screen-space error of one comparison (ComparisonImage, DESIGN.md 5).
std::string screenSpaceLine(const ComparisonImage& c) {
  return "screen-space |V1 - V2| over " + std::to_string(c.geometryPixels) + " geometry pixels: RMS " + fig(c.rms) + ", p99 " +
         fig(c.p99) + ", max " + fig(c.maxAbs);
}

int runPreview(const PreviewArgs& a, const Context&) {
  setThreads(a.threads);
  PreviewOptions opt;
  parseSize(a.size, opt.width, opt.height);
  if (!a.camera.empty()) opt.camera = parseCamera(a.camera);
  if (a.supersample < 1 || a.supersample > 8) throw UsageError("--ss must be 1..8");
  if (!(a.heatScale > 0) || !std::isfinite(a.heatScale)) throw UsageError("--heat-scale must be a positive number");
  // CLI11 has checked --view's name (IsMember) and that --camera, --view and --views exclude each other.
  const std::optional<PreviewView> view = a.view.empty() ? std::nullopt : parsePreviewView(a.view);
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
  // The cameras frame both scenes when comparing.
  std::vector<glm::dvec3> corners = sceneCorners(scene);
  if (compare) {
    other = loadPreviewScene(fs::u8path(a.compare), lo, log);
    std::vector<glm::dvec3> more = sceneCorners(other);
    corners.insert(corners.end(), more.begin(), more.end());
  }
  const double aspect = double(opt.width) / opt.height;
  const fs::path out = fs::u8path(a.output);
  std::vector<Shot> shots;
  if (a.views) {
    // OUT's stem + "-NAME.png" beside OUT.
    for (PreviewView v : previewViews()) {
      const std::string name = previewViewName(v);
      shots.push_back({name, previewViewCamera(v, scene, corners, aspect, opt.autoFovY, log),
                       out.parent_path() / fs::u8path(pathString(out.stem()) + "-" + name + ".png")});
    }
  } else if (opt.camera) {
    shots.push_back({"camera", *opt.camera, out});
  } else {
    // Without --view: se, the automatic three-quarter view (automaticCamera).
    const PreviewView v = view.value_or(PreviewView::SouthEast);
    shots.push_back({previewViewName(v), previewViewCamera(v, scene, corners, aspect, opt.autoFovY, log), out});
  }
  const auto t1 = std::chrono::steady_clock::now();

  nlohmann::json report = {{"input", a.input}, {"width", opt.width}, {"height", opt.height}, {"supersample", opt.supersample}};
  if (compare) report["compare"] = a.compare;
  nlohmann::json views = nlohmann::json::array();
  double sumRms = 0, sumP99 = 0, sumMax = 0;
  size_t measured = 0;  // views with geometry pixels (the others have no figures to average)
  size_t hitPixels = 0;
  char line[512];
  for (const Shot& shot : shots) {
    opt.camera = shot.camera;
    const std::string what = a.views ? "preview " + shot.name : "preview";
    PreviewImage img = renderPreview(scene, opt, compare, term.progress(what));
    term.endProgress();
    std::error_code ec;
    if (shot.output.has_parent_path()) fs::create_directories(shot.output.parent_path(), ec);
    const double onGeometry = 100.0 * double(img.hitPixels) / (double(img.width) * img.height);
    hitPixels += img.hitPixels;
    nlohmann::json j = {{"name", shot.name}, {"camera", formatCamera(img.camera)}, {"output", pathString(shot.output)},
                        {"hitPixels", img.hitPixels}};
    if (a.views) {
      std::snprintf(line, sizeof line, "view %s: camera %s -> %s, %.1f%% of pixels on geometry", shot.name.c_str(),
                    formatCamera(img.camera).c_str(), pathString(shot.output).c_str(), onGeometry);
      term.info(line);
    }
    if (compare) {
      PreviewImage right = renderPreview(other, opt, true, term.progress(what));
      term.endProgress();
      ComparisonImage c = composeComparison(img, right, a.heatScale, label(a.input), label(a.compare));
      writePng8Rgb(shot.output, c.width, c.height, c.rgb);
      std::snprintf(line, sizeof line, "%sdifference: max %.4g (white at >= %.3g)", a.views ? "  " : "", c.maxDifference, a.heatScale);
      std::string msg = line;
      if (c.mismatchedPixels) msg += ", " + std::to_string(c.mismatchedPixels) + " pixels where the geometry differs (magenta)";
      term.info(msg);
      term.info((a.views ? "  " : "") + screenSpaceLine(c));
      if (!c.geometryPixels)
        term.warn("view " + shot.name + ": no pixel shows geometry in both inputs; its screen-space figures are 0 and left out of the mean");
      j["compareHitPixels"] = right.hitPixels;
      j["pixels"] = c.geometryPixels;
      j["rms"] = c.rms;
      j["mean"] = c.mean;
      j["p99"] = c.p99;
      j["maxAbs"] = c.maxAbs;
      j["mismatchedPixels"] = c.mismatchedPixels;
      if (c.geometryPixels) ++measured, sumRms += c.rms, sumP99 += c.p99, sumMax += c.maxAbs;
    } else {
      writePng8Rgb(shot.output, img.width, img.height, img.rgb);
    }
    if (!a.views) term.info("camera: " + formatCamera(img.camera) + "   (" + (view ? "view " + shot.name + "; " : "") +
                            "pass it as --camera to render the same view)");
    views.push_back(std::move(j));
  }
  report["views"] = std::move(views);
  if (compare) {
    const double n = std::max<size_t>(measured, 1);
    report["mean"] = {{"views", measured}, {"rms", sumRms / n}, {"p99", sumP99 / n}, {"maxAbs", sumMax / n}};
    if (a.views) {
      std::snprintf(line, sizeof line, "mean over %zu views", measured);
      term.info(std::string("screen-space |V1 - V2|, ") + line + ": RMS " + fig(sumRms / n) + ", p99 " + fig(sumP99 / n) +
                ", max " + fig(sumMax / n));
    }
  }
  const auto t2 = std::chrono::steady_clock::now();
  const std::string where = a.views ? std::to_string(shots.size()) + " views" : pathString(out);
  std::snprintf(line, sizeof line, "preview: %s, %d x %d, %zu instances, %.1f%% of pixels on geometry, read %.2f s, render and write %.2f s",
                where.c_str(), opt.width, opt.height, scene.instances.size(),
                100.0 * double(hitPixels) / (double(opt.width) * opt.height * double(shots.size())),
                std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count());
  term.info(line);
  if (a.json) std::printf("%s\n", report.dump(2).c_str());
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
            "or --view a three-quarter view (view se) frames the scene; the camera used is printed.\n"
            "--compare draws [INPUT | MANIFEST2 | heat map of |V1 - V2|] with the same camera and prints the screen-space\n"
            "error: over the pixels that show geometry in both, e = the mean over the pixel's rays of V1 - V2 (linear);\n"
            "RMS of e, nearest-rank p99 and max of |e|.\n"
            "Views (computed from the scene; both scenes with --compare; north = -Z, east = +X):\n"
            "  se, sw, nw, ne  three-quarter views from the south-east (the default), south-west, north-west, north-east:\n"
            "                  azimuth 45, 135, 225, 315 degrees from +X towards +Z, elevation 35\n"
            "  top             straight down, north up\n"
            "  eye             a player's eye 1.7 m above the floor (0.55 of the scene's height in scenes lower than 3.1 m),\n"
            "                  inside the level, looking across it 10 degrees down, 60-degree vertical field of view\n"
            "--views writes OUT's stem + -NAME.png beside OUT for all six and, with --compare, the mean figures.\n"
            "--json prints per view: name, camera, output, hitPixels and with --compare pixels, rms, mean, p99, maxAbs,\n"
            "mismatchedPixels, compareHitPixels; and with --compare \"mean\": the mean rms, p99, maxAbs over the views.\n\n"
            "Examples:\n  aobake preview out/dungeon/manifest.json -o dungeon.png --compare out/dungeon_ref/manifest.json\n"
            "  aobake preview out/dungeon/manifest.json -o out/cmp.png --compare out/dungeon_ref/manifest.json --views --json\n");
  c->add_option("input", a->input, "Layout, manifest, NAME.bake.json or block (.glb, .gltf)")->required();
  c->add_option("-o,--output", a->output, "Output picture (PNG, 8-bit sRGB); with --views, the stem of the six")->required();
  c->add_option("--size", a->size, "Picture size WIDTHxHEIGHT in pixels")->default_val("1280x720");
  CLI::Option* camera =
      c->add_option("--camera", a->camera, "EX,EY,EZ,TX,TY,TZ,FOV: eye and target (world, metres), vertical field of view (degrees)");
  CLI::Option* view = c->add_option("--view", a->view, "A named view: " + joinNames())
                          ->check(CLI::IsMember(previewViewNames()))
                          ->excludes(camera);
  c->add_flag("--views", a->views, "All six views, one picture each (OUT's stem + -NAME.png)")->excludes(camera)->excludes(view);
  c->add_flag("--json", a->json, "Print the views, cameras and figures as JSON on stdout");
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
