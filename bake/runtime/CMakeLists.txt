# aobake::runtime, the assembly an engine embeds (DESIGN.md 4): blocks (grid + maps, from files or
# memory), instances, compositing into caller buffers, incremental updates, a C API (aobake_runtime.h)
# and a thin C++ API over it (aobake_runtime.hpp). Built static (aobake_runtime, which the pipeline
# links too) and shared (aobake_runtime_shared, file libaobake_runtime.so). Dependencies: OpenEXR and
# Imath (map and grid files), TBB when found (the default parallel loop; AOBAKE_RUNTIME_TBB=OFF leaves
# it out), glm and nlohmann/json (headers, to build only).
set(AOBAKE_RUNTIME_SOURCES
  errors.h block_mesh.h
  file_io.cpp json_file.cpp parallel.cpp progress.cpp
  tclip.cpp ao_grid.cpp box_index.cpp compositor.cpp
  exr_io.cpp grid_file.cpp layout.cpp baked_block.cpp
)
function(aobake_runtime_target name kind)
  add_library(${name} ${kind} ${AOBAKE_RUNTIME_SOURCES})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
  target_link_libraries(${name} PUBLIC glm::glm nlohmann_json::nlohmann_json OpenEXR::OpenEXR Imath::Imath)
  target_compile_definitions(${name} PUBLIC _USE_MATH_DEFINES)
  if(AOBAKE_RUNTIME_TBB)
    target_link_libraries(${name} PUBLIC TBB::tbb)
    target_compile_definitions(${name} PRIVATE AOBAKE_WITH_TBB)
  endif()
endfunction()
aobake_runtime_target(aobake_runtime STATIC)
