# aobake_core: the parts an engine can embed (no Embree): sampling, T_clip, gutter, grids, compositing.
add_library(aobake_core STATIC
  tclip.cpp
  ao_grid.cpp
  box_index.cpp
  compositor.cpp
  map_compare.cpp
  gutter.cpp
  progress.cpp
  memory_budget.cpp
)
target_include_directories(aobake_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(aobake_core PUBLIC TBB::tbb glm::glm)

# aobake_bake: ray casting on Embree (map bake, grid bake, reference).
add_library(aobake_bake STATIC
  ray_scene.cpp
  texel_raster.cpp
  ao_bake.cpp
  grid_bake.cpp
  level_scene.cpp
  contact_probe.cpp
  uv_quality.cpp
)
target_link_libraries(aobake_bake PUBLIC aobake_core embree TBB::tbb)

# aobake_pipeline: whole jobs from files to files (what the command line calls).
add_library(aobake_pipeline STATIC
  block_bake.cpp
  block_inspect.cpp
  level_assembly.cpp
  reference_bake.cpp
  compare_outputs.cpp
  preview_render.cpp
  preview_cameras.cpp
)
target_link_libraries(aobake_pipeline PUBLIC aobake_bake aobake_formats aobake_unwrap)

# aobake_unwrap: lightmap UVs (charts, LSCM through CGAL with Eigen, packing, the glTF copy).
find_package(CGAL REQUIRED)
find_package(Eigen3 3.1 REQUIRED NO_MODULE)
add_library(aobake_unwrap STATIC
  uv_unwrap.cpp
  uv_lscm.cpp
)
target_link_libraries(aobake_unwrap PUBLIC aobake_bake aobake_formats PRIVATE CGAL::CGAL Eigen3::Eigen)
set_source_files_properties(uv_lscm.cpp PROPERTIES COMPILE_DEFINITIONS CGAL_EIGEN3_ENABLED)
