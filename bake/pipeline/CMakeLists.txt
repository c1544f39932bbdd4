add_library(aobake_pipeline STATIC
  block_bake.cpp
  block_inspect.cpp
  level_assembly.cpp
  reference_bake.cpp
  compare_outputs.cpp
  preview_render.cpp
  preview_cameras.cpp
  memory_budget.cpp
  map_compare.cpp
  shard.cpp
)
target_link_libraries(aobake_pipeline PUBLIC aobake_trace aobake_formats aobake_uv)
