// aobake run-time assembly: a thin C++17 API over the C API (aobake_runtime.h). Errors become
// aobake::runtime_error (status + message); thread safety as the C API says.
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "aobake_runtime.h"

namespace aobake {

class runtime_error : public std::runtime_error {
 public:
  runtime_error(aobake_status s, const std::string& what) : std::runtime_error(what), status_(s) {}
  aobake_status status() const { return status_; }

 private:
  aobake_status status_;
};

using Matrix = std::array<double, 16>;  // column-major, block space -> world

class Level {
 public:
  Level() { check(aobake_runtime_create(&rt_)); }
  ~Level() { aobake_runtime_destroy(rt_); }
  Level(const Level&) = delete;
  Level& operator=(const Level&) = delete;
  Level(Level&& o) noexcept : rt_(std::exchange(o.rt_, nullptr)) {}
  Level& operator=(Level&& o) noexcept {
    std::swap(rt_, o.rt_);
    return *this;
  }

  void setModel(aobake_model m) { check(aobake_runtime_set_model(rt_, m)); }
  void setLookup(aobake_lookup l, double offset = 0.0) { check(aobake_runtime_set_lookup(rt_, l, offset)); }
  void setTaskHook(aobake_parallel_for_fn hook, void* user) { check(aobake_runtime_set_task_hook(rt_, hook, user)); }

  int loadBlock(const std::string& bakeJson, const std::string& name = "") {
    int id = -1;
    check(aobake_runtime_load_block(rt_, bakeJson.c_str(), name.empty() ? nullptr : name.c_str(), &id));
    return id;
  }
  int addBlock(const aobake_block_desc& d) {
    int id = -1;
    check(aobake_runtime_add_block(rt_, &d, &id));
    return id;
  }
  std::pair<int, int> blockSize(int block) const {
    int w = 0, h = 0;
    check(aobake_runtime_block_size(rt_, block, &w, &h));
    return {w, h};
  }

  int addInstance(int block, const Matrix& m, const std::string& name = "") {
    int id = -1;
    check(aobake_runtime_add_instance(rt_, block, m.data(), name.empty() ? nullptr : name.c_str(), &id));
    return id;
  }
  void moveInstance(int instance, const Matrix& m) { check(aobake_runtime_move_instance(rt_, instance, m.data())); }
  void removeInstance(int instance) { check(aobake_runtime_remove_instance(rt_, instance)); }
  int instanceBlock(int instance) const {
    int b = -1;
    check(aobake_runtime_instance_block(rt_, instance, &b));
    return b;
  }
  Matrix instanceMatrix(int instance) const {
    Matrix m{};
    check(aobake_runtime_instance_matrix(rt_, instance, m.data()));
    return m;
  }
  std::string instanceName(int instance) const {
    const char* n = nullptr;
    check(aobake_runtime_instance_name(rt_, instance, &n));
    return n;
  }
  // Loads a layout's blocks and instances; returns the new instances' ids.
  std::vector<int> loadLayout(const std::string& layout) {
    size_t before = 0, n = 0;
    check(aobake_runtime_instance_slots(rt_, &before));
    check(aobake_runtime_load_layout(rt_, layout.c_str(), nullptr, 0, &n));
    std::vector<int> ids(n);
    for (size_t k = 0; k < n; ++k) ids[k] = int(before + k);
    return ids;
  }
  std::vector<int> dirty() const {
    size_t n = 0;
    check(aobake_runtime_dirty(rt_, nullptr, 0, &n));
    std::vector<int> ids(n);
    check(aobake_runtime_dirty(rt_, ids.data(), ids.size(), &n));
    return ids;
  }
  // Clears every dirty mark (a level restored with current maps).
  void markClean() { check(aobake_runtime_mark_clean(rt_)); }
  // One instance's map (width * height of its block).
  std::vector<float> composite(int instance) {
    const auto [w, h] = blockSize(instanceBlock(instance));
    std::vector<float> v(size_t(w) * size_t(h));
    float* out = v.data();
    check(aobake_runtime_composite(rt_, &instance, 1, &out));
    return v;
  }
  // Every dirty instance: f(instance, map, width, height).
  template <class F>
  size_t compositeDirty(F&& f) {
    size_t n = 0;
    using Fn = std::remove_reference_t<F>;
    check(aobake_runtime_composite_dirty(
        rt_, [](void* u, int i, const float* v, int w, int h) { (*static_cast<Fn*>(u))(i, v, w, h); }, &f, &n));
    return n;
  }

  aobake_runtime* handle() const { return rt_; }

 private:
  void check(aobake_status s) const {
    if (s != AOBAKE_OK) throw runtime_error(s, aobake_runtime_last_error(rt_));
  }
  aobake_runtime* rt_ = nullptr;
};

}  // namespace aobake
