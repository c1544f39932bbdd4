/* aobake run-time assembly: the C API (C99). Link aobake::runtime (CMake: find_package(aobake CONFIG))
 * or `pkg-config --cflags --libs aobake-runtime`.
 *
 * A runtime holds blocks (what `aobake bake` wrote for each: its AO map, position and normal maps and
 * AO grid), the instances of a level (4x4 column-major matrices, double precision), and composites each
 * instance's AO map (visibility V = 1 - AO, glTF's occlusionTexture R channel) into a caller's buffer:
 * the same floats `aobake assemble` writes for the same layout and options.
 *
 * Errors: every function returns an aobake_status; on failure aobake_runtime_last_error() gives a
 * message naming the file and the element (valid until the next call on that runtime). No C++ exception
 * crosses this API.
 *
 * Incremental updates: adding, moving or removing an instance marks dirty every instance whose map the
 * change can alter (aobake_runtime_dirty lists them); compositing an instance clears its mark. The
 * runtime keeps what compositing derives from the blocks and the level (memory: about one byte per grid
 * point of each instance whose grid has been read), so a call after a small change only does the lookups.
 *
 * Thread safety: one call at a time per runtime (calls on distinct runtimes may run concurrently).
 * Compositing runs in parallel internally: on the caller's task hook (aobake_runtime_set_task_hook), or
 * else on TBB when the library was built with it (aobake_runtime_has_tbb), or else serially. The results
 * are the same for any hook and thread count.
 */
#ifndef AOBAKE_RUNTIME_H
#define AOBAKE_RUNTIME_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#define AOBAKE_API __declspec(dllexport)
#elif defined(__GNUC__)
#define AOBAKE_API __attribute__((visibility("default")))
#else
#define AOBAKE_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

typedef enum aobake_status {
  AOBAKE_OK = 0,
  AOBAKE_ERROR_ARGUMENT = 1, /* a null pointer, an unknown id, a value out of range */
  AOBAKE_ERROR_INPUT = 2,    /* a file or array that is missing, malformed or inconsistent */
  AOBAKE_ERROR_MEMORY = 3,   /* out of memory */
  AOBAKE_ERROR_INTERNAL = 4, /* a bug: please report it with the message */
  AOBAKE_ERROR_OUTPUT = 5    /* a file could not be written (disk full, permissions) */
} aobake_status;

typedef enum aobake_model {
  AOBAKE_MODEL_CONE = 0,  /* the occluded set as a cone about d, clipped by the receiver's plane (T_clip) */
  AOBAKE_MODEL_SIMPLE = 1 /* A, without direction */
} aobake_model;

typedef enum aobake_lookup {
  AOBAKE_LOOKUP_PLANE = 0, /* tangent-plane-aware (the default): corners behind the receiver drop out */
  AOBAKE_LOOKUP_PLAIN = 1  /* the thesis's trilinear lookup */
} aobake_lookup;

typedef struct aobake_runtime aobake_runtime;

/* The library's version ("0.1.0"). */
AOBAKE_API const char* aobake_version(void);

AOBAKE_API aobake_status aobake_runtime_create(aobake_runtime** out);
AOBAKE_API void aobake_runtime_destroy(aobake_runtime* rt); /* null is fine */
/* The message of the last failed call on rt ("" when none). */
AOBAKE_API const char* aobake_runtime_last_error(const aobake_runtime* rt);

/* Options (defaults: cone, plane, offset 0: what `aobake assemble` uses). offset is in the neighbour
 * grid's point spacings, 0 to 1 (plane lookup only). */
AOBAKE_API aobake_status aobake_runtime_set_model(aobake_runtime* rt, aobake_model model);
AOBAKE_API aobake_status aobake_runtime_set_lookup(aobake_runtime* rt, aobake_lookup lookup, double offset);

/* A task hook: run body(ctx, begin, end) over disjoint ranges covering [0, n) (each about `grain`
 * long), possibly concurrently, and return when all have run. Null: the default (TBB or serial). */
typedef void (*aobake_range_fn)(void* ctx, size_t begin, size_t end);
typedef void (*aobake_parallel_for_fn)(void* user, size_t n, size_t grain, aobake_range_fn body, void* ctx);
AOBAKE_API aobake_status aobake_runtime_set_task_hook(aobake_runtime* rt, aobake_parallel_for_fn hook, void* user);
AOBAKE_API int aobake_runtime_has_tbb(void);

/* Blocks. From files: NAME.bake.json and the maps and grid it lists (name null: the report's). A loaded
 * block with a grid also holds its points packed for the lookups: 32 bytes per grid point (1 MiB for
 * 32 x 32 x 32), besides the grid itself. */
AOBAKE_API aobake_status aobake_runtime_load_block(aobake_runtime* rt, const char* bake_json, const char* name,
                                                   int* out_block);
/* From memory (everything is copied). Arrays are width*height texels, row-major, row 0 = top (v = 0). */
typedef struct aobake_block_desc {
  const char* name;
  int width, height;
  const float* visibility;   /* the block's own map V */
  const float* position;     /* xyz per texel, block space */
  const float* normal;       /* xyz per texel, unit (zero where no surface) */
  const uint8_t* covered;    /* 1 where covered */
  const uint8_t* surface;    /* 1 where covered or gutter; null: where the normal is not zero */
  float distance;            /* the bake's ray distance D */
  /* The AO grid (grid_A null: the block casts nothing on its neighbours). Point (i, j, k) sits at
   * min + (i/(nx-1), j/(ny-1), k/(nz-1)) * (max - min); index i + nx*(j + ny*k). */
  int grid_res[3];
  float grid_min[3], grid_max[3];
  const float* grid_A;       /* nx*ny*nz occlusion fractions in [0, 1] */
  const float* grid_d;       /* xyz per point, unit average occluded directions (zero: none); null: no directions */
} aobake_block_desc;
AOBAKE_API aobake_status aobake_runtime_add_block(aobake_runtime* rt, const aobake_block_desc* desc, int* out_block);
AOBAKE_API aobake_status aobake_runtime_block_size(const aobake_runtime* rt, int block, int* width, int* height);
AOBAKE_API aobake_status aobake_runtime_find_block(const aobake_runtime* rt, const char* name, int* out_block);

/* Instances: matrix = 16 doubles, column-major (block space -> world). Ids stay valid until removed and
 * are not reused. name null: BLOCK-ID. */
AOBAKE_API aobake_status aobake_runtime_add_instance(aobake_runtime* rt, int block, const double matrix[16],
                                                     const char* name, int* out_instance);
AOBAKE_API aobake_status aobake_runtime_move_instance(aobake_runtime* rt, int instance, const double matrix[16]);
AOBAKE_API aobake_status aobake_runtime_remove_instance(aobake_runtime* rt, int instance);
/* The instance's matrix (16 doubles, column-major). */
AOBAKE_API aobake_status aobake_runtime_instance_matrix(const aobake_runtime* rt, int instance, double matrix[16]);
AOBAKE_API aobake_status aobake_runtime_instance_block(const aobake_runtime* rt, int instance, int* out_block);
/* The instance's name (valid until it is removed or the runtime destroyed). */
AOBAKE_API aobake_status aobake_runtime_instance_name(const aobake_runtime* rt, int instance, const char** out_name);
/* How many instance ids were handed out so far (the next instance gets this id). */
AOBAKE_API aobake_status aobake_runtime_instance_slots(const aobake_runtime* rt, size_t* count);
/* A layout file (`aobake assemble`'s input): loads the blocks it uses (reusing loaded blocks of the same
 * name) and adds its instances in order. ids (may be null) gets up to capacity of their ids; count gets
 * how many were added. */
AOBAKE_API aobake_status aobake_runtime_load_layout(aobake_runtime* rt, const char* layout, int* ids, size_t capacity,
                                                    size_t* count);

/* Instances whose map may have changed since they were last composited, ascending: ids gets up to
 * capacity of them, count how many there are (call with capacity 0 to size the array). */
AOBAKE_API aobake_status aobake_runtime_dirty(const aobake_runtime* rt, int* ids, size_t capacity, size_t* count);
/* Clears every dirty mark: for a level restored with maps that are current (e.g. from the engine's cache). */
AOBAKE_API aobake_status aobake_runtime_mark_clean(aobake_runtime* rt);

/* Composites instances[0..n) into outputs[k] (each width*height floats of its block). Works through them in
 * batches of about 2^20 texels, so it holds at most one batch of maps (about 4 MB) beside the outputs. */
AOBAKE_API aobake_status aobake_runtime_composite(aobake_runtime* rt, const int* instances, size_t n,
                                                  float* const* outputs);
/* The same for every dirty instance: out(user, instance, map, width, height) gets each map (valid
 * during the call), ascending; count (may be null) how many were composited. */
typedef void (*aobake_map_fn)(void* user, int instance, const float* visibility, int width, int height);
AOBAKE_API aobake_status aobake_runtime_composite_dirty(aobake_runtime* rt, aobake_map_fn out, void* user,
                                                        size_t* count);

/* Writes a map as an EXR file like `aobake assemble` does (channel Y, float32; atomically). */
AOBAKE_API aobake_status aobake_write_map_exr(const char* path, const float* visibility, int width, int height);

#ifdef __cplusplus
}
#endif

#endif /* AOBAKE_RUNTIME_H */
