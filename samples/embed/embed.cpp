// Embedding aobake's run-time assembly from C++ (the thin API over the C one): load a layout,
// composite every map into OUT/NAME.ao.exr, then move one instance by 1 cm, recomposite only the maps
// that change (into OUT/moved/) and time it.
//   embed_cpp LAYOUT OUT [MOVED_INSTANCE]
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include <aobake_runtime.hpp>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: embed_cpp LAYOUT OUT [MOVED_INSTANCE]\n");
    return 2;
  }
  try {
    aobake::Level level;
    const std::vector<int> ids = level.loadLayout(argv[1]);
    const std::string out = argv[2];
    auto writeTo = [&](const std::string& dir) {
      return [&level, dir](int id, const float* v, int w, int h) {
        const std::string path = dir + "/" + level.instanceName(id) + ".ao.exr";
        if (aobake_write_map_exr(path.c_str(), v, w, h) != AOBAKE_OK) throw std::runtime_error("cannot write " + path);
      };
    };
    auto t0 = std::chrono::steady_clock::now();
    const size_t n = level.compositeDirty(writeTo(out));
    const double all = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%zu instances, %zu maps composited and written in %.3f s\n", ids.size(), n, all);
    if (argc > 3) {
      int id = -1;
      for (int i : ids)
        if (level.instanceName(i) == argv[3]) id = i;
      if (id < 0) throw std::runtime_error(std::string("no instance ") + argv[3]);
      aobake::Matrix m = level.instanceMatrix(id);
      m[13] += 0.01;  // up by 1 cm
      level.moveInstance(id, m);
      const size_t dirty = level.dirty().size();
      std::filesystem::create_directories(out + "/moved");
      t0 = std::chrono::steady_clock::now();
      level.compositeDirty(writeTo(out + "/moved"));
      const double again = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("moved %s up by 1 cm: %zu of %zu maps recomposited and written in %.3f s\n", argv[3], dirty,
                  ids.size(), again);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "embed_cpp: %s\n", e.what());
    return 3;
  }
  return 0;
}
