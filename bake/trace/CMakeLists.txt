add_library(aobake_trace STATIC
  ray_scene.cpp
  texel_raster.cpp
  ao_bake.cpp
  grid_bake.cpp
  level_scene.cpp
  contact_probe.cpp
  uv_quality.cpp
  gutter.cpp
)
target_link_libraries(aobake_trace PUBLIC aobake_runtime embree TBB::tbb)
