// Benchmark blocks: a bumpy heightfield terrain tile of 2 x n^2 triangles with planar, non-overlapping
// UVs (n = 230: 105,800 triangles).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "bake/runtime/block_mesh.h"
#include "bake/trace/ray_scene.h"

namespace aobake {

// The 2 n^2 triangles of an (n+1) x (n+1) vertex grid (row-major), counter-clockwise seen from +y.
inline void addGridTriangles(BlockMesh& m, int n) {
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      m.triangles.emplace_back(a, c, d), m.triSource.push_back(0);
      m.triangles.emplace_back(a, d, b), m.triSource.push_back(0);
    }
}

// The benchmarks' plain Embree scene of a mesh: default flags and build quality, no filter (not the
// baker's BlockScene). Release with rtcReleaseScene.
inline RTCScene plainEmbreeScene(const BlockMesh& mesh) {
  RTCDevice dev = embreeDevice();
  RTCScene scene = rtcNewScene(dev);
  RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, mesh.positions.data(), 0,
                             sizeof(glm::vec3), mesh.positions.size());
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.triangles.data(), 0,
                             3 * sizeof(uint32_t), mesh.triangles.size());
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene);
  return scene;
}

inline BlockMesh terrain(int n) {
  BlockMesh m;
  PrimitiveSource s;
  s.mesh = 0, s.primitive = 0;
  m.sources.push_back(s);
  const float size = 4.0f;
  auto height = [](float x, float z) {
    return 0.15f * std::sin(3.1f * x) * std::cos(2.3f * z) + 0.05f * std::sin(11.0f * x + 4.0f * z);
  };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      float u = float(i) / n, v = float(j) / n;
      float x = (u - 0.5f) * size, z = (v - 0.5f) * size;
      m.positions.emplace_back(x, height(x, z), z);
      const float e = 1e-3f;
      glm::vec3 dx(2 * e, height(x + e, z) - height(x - e, z), 0), dz(0, height(x, z + e) - height(x, z - e), 2 * e);
      m.normals.push_back(glm::normalize(glm::cross(dz, dx)));
      m.uvs.emplace_back(0.01f + 0.98f * u, 0.01f + 0.98f * v);
    }
  addGridTriangles(m, n);
  return m;
}

}  // namespace aobake

namespace aobake {

// The heightfield of the plain-Embree comparison (issue 13): y = 0.15 sin(25u) cos(31v) + 0.05 sin(97u + 53v)
// over the unit square (x = u, z = v), UV = (u, v), 2 x n^2 triangles (n = 320: 204,800).
inline BlockMesh heightfield(int n) {
  BlockMesh m;
  PrimitiveSource s;
  s.mesh = 0, s.primitive = 0;
  m.sources.push_back(s);
  auto height = [](double u, double v) { return 0.15 * std::sin(25.0 * u) * std::cos(31.0 * v) + 0.05 * std::sin(97.0 * u + 53.0 * v); };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double u = double(i) / n, v = double(j) / n, e = 1e-5;
      m.positions.emplace_back(float(u), float(height(u, v)), float(v));
      glm::dvec3 du(2 * e, height(u + e, v) - height(u - e, v), 0), dv(0, height(u, v + e) - height(u, v - e), 2 * e);
      m.normals.push_back(glm::vec3(glm::normalize(glm::cross(dv, du))));
      m.uvs.emplace_back(float(u), float(v));
    }
  addGridTriangles(m, n);
  return m;
}

}  // namespace aobake

namespace aobake {

// Seconds on a steady clock.
inline double benchNow() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// The command line both heightfield benchmarks take: [--EXTRA V] [--samples S] [--n N] [--distance D]
// [--repeat K] [--json], EXTRA being each one's own size option (--resolution, --points). False (usage
// printed) on anything else.
struct BenchArgs {
  int extra = 0, samples = 0, n = 320, repeat = 3;
  float distance = 0.5f;
  bool json = false;
};
inline bool parseBenchArgs(int argc, char** argv, const char* program, const char* extraName, BenchArgs& a) {
  const std::string extra = std::string("--") + extraName;
  for (int i = 1; i < argc; ++i) {
    const bool more = i + 1 < argc;
    if (!std::strcmp(argv[i], "--json")) a.json = true;
    else if (more && argv[i] == extra) a.extra = std::atoi(argv[++i]);
    else if (more && !std::strcmp(argv[i], "--samples")) a.samples = std::atoi(argv[++i]);
    else if (more && !std::strcmp(argv[i], "--n")) a.n = std::atoi(argv[++i]);
    else if (more && !std::strcmp(argv[i], "--distance")) a.distance = float(std::atof(argv[++i]));
    else if (more && !std::strcmp(argv[i], "--repeat")) a.repeat = std::max(1, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: %s [%s V] [--samples S] [--n N] [--distance D] [--repeat K] [--json]\n", program, extra.c_str());
      return false;
    }
  }
  return true;
}

}  // namespace aobake
