// The C API (aobake_runtime.h) over aobake::Runtime: every entry point catches everything.
#include "bake/runtime/aobake_runtime.h"

#include <cstring>
#include <new>
#include <stdexcept>
#include <string>

#include "bake/runtime/errors.h"
#include "bake/runtime/exr_io.h"
#include "bake/runtime/runtime.h"

struct aobake_runtime {
  aobake::Runtime rt;
  std::string error;
  aobake_parallel_for_fn hook = nullptr;
  void* hookUser = nullptr;
};

namespace {

template <class F>
aobake_status guarded(aobake_runtime* h, F&& f) {
  std::string message;
  aobake_status s = AOBAKE_OK;
  try {
    f();
  } catch (const aobake::InputError& e) {
    s = AOBAKE_ERROR_INPUT, message = e.what();
  } catch (const aobake::Error& e) {
    s = e.code == aobake::ExitCode::BadInput        ? AOBAKE_ERROR_INPUT
        : e.code == aobake::ExitCode::OutputFailure ? AOBAKE_ERROR_OUTPUT
                                                    : AOBAKE_ERROR_INTERNAL;
    message = e.what();
  } catch (const std::bad_alloc&) {
    s = AOBAKE_ERROR_MEMORY, message = "out of memory";
  } catch (const std::out_of_range& e) {
    s = AOBAKE_ERROR_ARGUMENT, message = e.what();
  } catch (const std::invalid_argument& e) {
    s = AOBAKE_ERROR_ARGUMENT, message = e.what();
  } catch (const std::exception& e) {
    s = AOBAKE_ERROR_INTERNAL, message = e.what();
  } catch (...) {
    s = AOBAKE_ERROR_INTERNAL, message = "unknown error";
  }
  if (h) {
    try {
      h->error = message;
    } catch (...) {
    }
  }
  return s;
}

void need(const void* p, const char* what) {
  if (!p) throw std::invalid_argument(std::string(what) + " is null");
}

glm::dmat4 matrixOf(const double* m) {
  need(m, "matrix");
  glm::dmat4 out;
  std::memcpy(&out[0][0], m, 16 * sizeof(double));
  return out;
}

}  // namespace

extern "C" {

const char* aobake_version(void) { return AOBAKE_VERSION; }

aobake_status aobake_runtime_create(aobake_runtime** out) {
  if (!out) return AOBAKE_ERROR_ARGUMENT;
  *out = nullptr;
  try {
    *out = new aobake_runtime();
  } catch (...) {
    return AOBAKE_ERROR_MEMORY;
  }
  return AOBAKE_OK;
}

void aobake_runtime_destroy(aobake_runtime* rt) { delete rt; }

const char* aobake_runtime_last_error(const aobake_runtime* rt) { return rt ? rt->error.c_str() : "runtime is null"; }

aobake_status aobake_runtime_set_model(aobake_runtime* rt, aobake_model model) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(rt, [&] {
    if (model != AOBAKE_MODEL_CONE && model != AOBAKE_MODEL_SIMPLE) throw std::invalid_argument("unknown model");
    rt->rt.options.model = model == AOBAKE_MODEL_CONE ? aobake::OcclusionModel::Cone : aobake::OcclusionModel::Simple;
  });
}

aobake_status aobake_runtime_set_lookup(aobake_runtime* rt, aobake_lookup lookup, double offset) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(rt, [&] {
    if (lookup != AOBAKE_LOOKUP_PLANE && lookup != AOBAKE_LOOKUP_PLAIN) throw std::invalid_argument("unknown lookup");
    if (!(offset >= 0.0 && offset <= 1.0)) throw std::invalid_argument("lookup offset must lie in [0, 1] (grid point spacings)");
    rt->rt.options.lookup = lookup == AOBAKE_LOOKUP_PLANE ? aobake::GridLookup::Plane : aobake::GridLookup::Plain;
    rt->rt.options.lookupOffset = offset;
  });
}

aobake_status aobake_runtime_set_task_hook(aobake_runtime* rt, aobake_parallel_for_fn hook, void* user) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(rt, [&] {
    rt->hook = hook, rt->hookUser = user;
    if (!hook) {
      rt->rt.options.parallel = {};
      return;
    }
    rt->rt.options.parallel = [rt](size_t n, size_t grain, const aobake::RangeBody& body) {
      struct Ctx {
        const aobake::RangeBody* body;
      } ctx{&body};
      rt->hook(rt->hookUser, n, grain, [](void* c, size_t b, size_t e) { (*static_cast<Ctx*>(c)->body)(b, e); }, &ctx);
    };
  });
}

int aobake_runtime_has_tbb(void) { return aobake::parallelHasTbb() ? 1 : 0; }

aobake_status aobake_runtime_load_block(aobake_runtime* rt, const char* bake_json, const char* name, int* out_block) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(rt, [&] {
    need(bake_json, "bake_json");
    const int id = rt->rt.loadBlock(std::filesystem::u8path(bake_json), name ? name : "");
    if (out_block) *out_block = id;
  });
}

aobake_status aobake_runtime_add_block(aobake_runtime* rt, const aobake_block_desc* desc, int* out_block) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(rt, [&] {
    need(desc, "desc");
    need(desc->name, "desc->name");
    aobake::BlockData d;
    d.name = desc->name;
    d.width = desc->width, d.height = desc->height;
    d.visibility = desc->visibility, d.position = desc->position, d.normal = desc->normal;
    d.covered = desc->covered, d.surface = desc->surface;
    d.distance = desc->distance;
    if (desc->grid_A) {
      d.hasGrid = true;
      aobake::AoGrid& g = d.grid;
      for (int a = 0; a < 3; ++a) {
        if (desc->grid_res[a] < 1 || desc->grid_res[a] > 4096)
          throw aobake::InputError(std::string("block \"") + desc->name + "\": grid resolution must be 1 to 4096 per axis");
        g.res[a] = desc->grid_res[a];
        g.bounds.lo[a] = desc->grid_min[a], g.bounds.hi[a] = desc->grid_max[a];
      }
      g.distance = desc->distance;
      g.A.assign(desc->grid_A, desc->grid_A + g.points());
      g.hasDirection = desc->grid_d != nullptr;
      if (g.hasDirection) {
        g.d.resize(g.points());
        for (size_t n = 0; n < g.points(); ++n) g.d[n] = {desc->grid_d[3 * n], desc->grid_d[3 * n + 1], desc->grid_d[3 * n + 2]};
      }
    }
    const int id = rt->rt.addBlock(d);
    if (out_block) *out_block = id;
  });
}

aobake_status aobake_runtime_block_size(const aobake_runtime* rt, int block, int* width, int* height) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(const_cast<aobake_runtime*>(rt), [&] {
    const aobake::BakedBlock& b = rt->rt.block(block);
    if (width) *width = b.width;
    if (height) *height = b.height;
  });
}

aobake_status aobake_runtime_find_block(const aobake_runtime* rt, const char* name, int* out_block) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(const_cast<aobake_runtime*>(rt), [&] {
    need(name, "name");
    need(out_block, "out_block");
    *out_block = rt->rt.findBlock(name);
    if (*out_block < 0) throw std::out_of_range(std::string("no block \"") + name + "\"");
  });
}

aobake_status aobake_runtime_add_instance(aobake_runtime* rt, int block, const double matrix[16], const char* name,
                                          int* out_instance) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(rt, [&] {
    if (block < 0 || size_t(block) >= rt->rt.blockCount()) throw std::out_of_range("no block " + std::to_string(block));
    const int id = rt->rt.addInstance(block, matrixOf(matrix), name ? name : "");
    if (out_instance) *out_instance = id;
  });
}

aobake_status aobake_runtime_move_instance(aobake_runtime* rt, int instance, const double matrix[16]) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(rt, [&] { rt->rt.moveInstance(instance, matrixOf(matrix)); });
}

aobake_status aobake_runtime_remove_instance(aobake_runtime* rt, int instance) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(rt, [&] { rt->rt.removeInstance(instance); });
}

aobake_status aobake_runtime_instance_block(const aobake_runtime* rt, int instance, int* out_block) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(const_cast<aobake_runtime*>(rt), [&] {
    need(out_block, "out_block");
    *out_block = rt->rt.instanceBlock(instance);
  });
}

aobake_status aobake_runtime_instance_matrix(const aobake_runtime* rt, int instance, double matrix[16]) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(const_cast<aobake_runtime*>(rt), [&] {
    need(matrix, "matrix");
    const glm::dmat4 m = rt->rt.instanceTransform(instance);
    std::memcpy(matrix, &m[0][0], 16 * sizeof(double));
  });
}

aobake_status aobake_runtime_instance_name(const aobake_runtime* rt, int instance, const char** out_name) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(const_cast<aobake_runtime*>(rt), [&] {
    need(out_name, "out_name");
    *out_name = rt->rt.instanceName(instance).c_str();
  });
}

aobake_status aobake_runtime_instance_slots(const aobake_runtime* rt, size_t* count) {
  if (!rt || !count) return AOBAKE_ERROR_ARGUMENT;
  *count = rt->rt.instanceSlots();
  return AOBAKE_OK;
}

aobake_status aobake_runtime_load_layout(aobake_runtime* rt, const char* layout, int* ids, size_t capacity, size_t* count) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(rt, [&] {
    need(layout, "layout");
    const std::vector<int> added = rt->rt.loadLayout(std::filesystem::u8path(layout));
    for (size_t k = 0; ids && k < added.size() && k < capacity; ++k) ids[k] = added[k];
    if (count) *count = added.size();
  });
}

aobake_status aobake_runtime_dirty(const aobake_runtime* rt, int* ids, size_t capacity, size_t* count) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(const_cast<aobake_runtime*>(rt), [&] {
    const std::vector<int> d = rt->rt.dirty();
    for (size_t k = 0; ids && k < d.size() && k < capacity; ++k) ids[k] = d[k];
    if (count) *count = d.size();
  });
}

aobake_status aobake_runtime_mark_clean(aobake_runtime* rt) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(rt, [&] { rt->rt.markClean(); });
}

aobake_status aobake_runtime_composite(aobake_runtime* rt, const int* instances, size_t n, float* const* outputs) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(rt, [&] {
    if (n == 0) return;
    need(instances, "instances");
    need(outputs, "outputs");
    std::vector<int> which(instances, instances + n);
    std::vector<float*> dest(size_t(rt->rt.instanceSlots()), nullptr);
    for (size_t k = 0; k < n; ++k) {
      if (!rt->rt.hasInstance(which[k])) throw std::out_of_range("no instance " + std::to_string(which[k]));
      need(outputs[k], "outputs[k]");
      if (dest[size_t(which[k])]) throw std::invalid_argument("instance " + std::to_string(which[k]) + " is listed twice");
      dest[size_t(which[k])] = outputs[k];
    }
    rt->rt.composite(which, [&](const aobake::Runtime::Result& r) {
      std::memcpy(dest[size_t(r.instance)], r.visibility->data(), r.visibility->size() * sizeof(float));
    });
  });
}

aobake_status aobake_runtime_composite_dirty(aobake_runtime* rt, aobake_map_fn out, void* user, size_t* count) {
  if (!rt) return AOBAKE_ERROR_ARGUMENT;
  return guarded(rt, [&] {
    need(reinterpret_cast<const void*>(out), "out");
    const std::vector<int> which = rt->rt.dirty();
    rt->rt.composite(which, [&](const aobake::Runtime::Result& r) {
      const aobake::BakedBlock& b = rt->rt.block(rt->rt.instanceBlock(r.instance));
      out(user, r.instance, r.visibility->data(), b.width, b.height);
    });
    if (count) *count = which.size();
  });
}

aobake_status aobake_write_map_exr(const char* path, const float* visibility, int width, int height) {
  return guarded(nullptr, [&] {
    need(path, "path");
    need(visibility, "visibility");
    if (width <= 0 || height <= 0) throw std::invalid_argument("width and height must be positive");
    aobake::ExrImage img;
    img.width = width, img.height = height;
    img.channels = {"Y"};
    img.planes = {std::vector<float>(visibility, visibility + size_t(width) * size_t(height))};
    img.set("aobake:content", std::string("visibility V = 1 - AO of an assembled instance (1 = unoccluded)"));
    aobake::writeExr(std::filesystem::u8path(path), img);
  });
}

}  // extern "C"
