/* Embedding aobake's run-time assembly from C: load a layout (its baked blocks and instances),
 * composite every instance's AO map, write them as OUT/NAME.ao.exr, then move one instance and
 * recomposite only the instances that change.
 *   embed_c LAYOUT OUT [MOVED_INSTANCE]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <aobake_runtime.h>

struct out_dir {
  aobake_runtime* rt;
  const char* dir;
  int failed;
};

static void write_map(void* user, int instance, const float* v, int w, int h) {
  struct out_dir* o = (struct out_dir*)user;
  const char* name = NULL;
  char path[4096];
  if (aobake_runtime_instance_name(o->rt, instance, &name) != AOBAKE_OK) {
    o->failed = 1;
    return;
  }
  snprintf(path, sizeof path, "%s/%s.ao.exr", o->dir, name);
  if (aobake_write_map_exr(path, v, w, h) != AOBAKE_OK) {
    fprintf(stderr, "embed_c: cannot write %s\n", path);
    o->failed = 1;
  }
}

int main(int argc, char** argv) {
  aobake_runtime* rt = NULL;
  struct out_dir out;
  size_t count = 0, dirty = 0;
  if (argc < 3) {
    fprintf(stderr, "usage: embed_c LAYOUT OUT [MOVED_INSTANCE]\n");
    return 2;
  }
  if (aobake_runtime_create(&rt) != AOBAKE_OK) return 1;
  if (aobake_runtime_load_layout(rt, argv[1], NULL, 0, &count) != AOBAKE_OK) {
    fprintf(stderr, "embed_c: %s\n", aobake_runtime_last_error(rt));
    aobake_runtime_destroy(rt);
    return 3;
  }
  out.rt = rt, out.dir = argv[2], out.failed = 0;
  if (aobake_runtime_composite_dirty(rt, write_map, &out, &dirty) != AOBAKE_OK || out.failed) {
    fprintf(stderr, "embed_c: %s\n", aobake_runtime_last_error(rt));
    aobake_runtime_destroy(rt);
    return 1;
  }
  printf("aobake %s: %zu instances, %zu maps composited\n", aobake_version(), count, dirty);
  if (argc > 3) { /* move one instance up by 1 cm: only its neighbourhood is recomposited */
    int id = -1;
    size_t slots = 0, k;
    aobake_runtime_instance_slots(rt, &slots);
    for (k = 0; k < slots; ++k) {
      const char* name = NULL;
      if (aobake_runtime_instance_name(rt, (int)k, &name) == AOBAKE_OK && strcmp(name, argv[3]) == 0) id = (int)k;
    }
    if (id < 0) {
      fprintf(stderr, "embed_c: no instance %s\n", argv[3]);
      aobake_runtime_destroy(rt);
      return 2;
    }
    {
      double m[16];
      if (aobake_runtime_instance_matrix(rt, id, m) != AOBAKE_OK) return 1;
      m[13] += 0.01;
      if (aobake_runtime_move_instance(rt, id, m) != AOBAKE_OK ||
          aobake_runtime_dirty(rt, NULL, 0, &dirty) != AOBAKE_OK) {
        fprintf(stderr, "embed_c: %s\n", aobake_runtime_last_error(rt));
        aobake_runtime_destroy(rt);
        return 1;
      }
      printf("moved %s up by 1 cm: %zu of %zu maps to recomposite\n", argv[3], dirty, count);
    }
  }
  aobake_runtime_destroy(rt);
  return 0;
}
