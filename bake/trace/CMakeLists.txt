add_library(aobake_trace STATIC
  ray_scene.cpp
  texel_raster.cpp
  ao_bake.cpp
  direction_batch.cpp
  grid_bake.cpp
  level_scene.cpp
  contact_probe.cpp
  uv_quality.cpp
  gutter.cpp
)
target_link_libraries(aobake_trace PUBLIC aobake_runtime embree TBB::tbb)
# No errno from square roots and no floating-point traps (neither changes a value), so the direction
# loops (direction_batch.cpp) vectorize; no contraction into FMA, so a build for a CPU that has it still
# casts the rays its vector and scalar paths agree on.
target_compile_options(aobake_trace PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno -fno-trapping-math -ffp-contract=off>)
