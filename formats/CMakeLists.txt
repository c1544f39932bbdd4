# aobake_formats: files in and out (glTF, EXR, PNG, JSON reports, atomic writes).
add_library(aobake_formats STATIC
  tinygltf_impl.cpp
  gltf_reader.cpp
  file_util.cpp
  png_io.cpp
  bake_report.cpp
  gltf_writer.cpp
  level_gltf.cpp
  heatmap.cpp
  gltf_uv_writer.cpp
  depfile.cpp
  glb_container.cpp
)
target_include_directories(aobake_formats PUBLIC ${PROJECT_SOURCE_DIR} /usr/include/stb)
target_link_libraries(aobake_formats PUBLIC aobake_runtime nlohmann_json::nlohmann_json OpenEXR::OpenEXR
  OpenMeshCore PNG::PNG xxhash)
target_compile_definitions(aobake_formats PUBLIC _USE_MATH_DEFINES)
