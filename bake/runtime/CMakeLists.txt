# aobake::runtime, the assembly an engine embeds (DESIGN.md 4): blocks (grid + maps, from files or
# memory), instances, compositing into caller buffers, incremental updates, a C API (aobake_runtime.h)
# and a thin C++ API over it (aobake_runtime.hpp). Built static (aobake_runtime, which the pipeline
# links too) and shared (aobake_runtime_shared, file libaobake_runtime.so). Dependencies: OpenEXR and
# Imath (map and grid files), TBB when found (the default parallel loop; AOBAKE_RUNTIME_TBB=OFF leaves
# it out), glm and nlohmann/json (headers, to build only).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(AOBAKE_RUNTIME_SOURCES
  errors.h block_mesh.h float_lanes.h
  file_io.cpp json_file.cpp parallel.cpp progress.cpp
  tclip.cpp ao_grid.cpp box_index.cpp compositor.cpp
  exr_io.cpp grid_file.cpp layout.cpp baked_block.cpp
  runtime.cpp c_api.cpp aobake_runtime.h aobake_runtime.hpp
)
# Compiled once (position-independent, C++ insides hidden) for both libraries.
add_library(aobake_runtime_objects OBJECT ${AOBAKE_RUNTIME_SOURCES})
set_target_properties(aobake_runtime_objects PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(aobake_runtime_objects PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(aobake_runtime_objects PRIVATE glm::glm nlohmann_json::nlohmann_json OpenEXR::OpenEXR Imath::Imath)
target_compile_definitions(aobake_runtime_objects PRIVATE _USE_MATH_DEFINES)
if(AOBAKE_RUNTIME_TBB)
  target_link_libraries(aobake_runtime_objects PRIVATE TBB::tbb)
  target_compile_definitions(aobake_runtime_objects PRIVATE AOBAKE_WITH_TBB)
endif()
foreach(name aobake_runtime aobake_runtime_shared)
  if(name STREQUAL aobake_runtime)
    add_library(${name} STATIC $<TARGET_OBJECTS:aobake_runtime_objects>)
  else()
    add_library(${name} SHARED $<TARGET_OBJECTS:aobake_runtime_objects>)
  endif()
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/aobake>)
  # The C++ insides (glm, nlohmann/json) are for the project's own libraries; the installed API is C.
  target_link_libraries(${name} PUBLIC $<BUILD_INTERFACE:glm::glm> $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
    PRIVATE OpenEXR::OpenEXR Imath::Imath)
  target_compile_definitions(${name} PUBLIC $<BUILD_INTERFACE:_USE_MATH_DEFINES>)
  if(AOBAKE_RUNTIME_TBB)
    target_link_libraries(${name} PRIVATE TBB::tbb)
  endif()
endforeach()
# The shared library exports the C API only (AOBAKE_API).
set_target_properties(aobake_runtime_shared PROPERTIES OUTPUT_NAME aobake_runtime VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR})
target_link_options(aobake_runtime_shared PRIVATE -Wl,--exclude-libs,ALL -Wl,--as-needed)
set_target_properties(aobake_runtime PROPERTIES EXPORT_NAME runtime_static)
set_target_properties(aobake_runtime_shared PROPERTIES EXPORT_NAME runtime)

# cmake --install: headers, both libraries, a CMake package (find_package(aobake CONFIG) ->
# aobake::runtime, shared, and aobake::runtime_static) and a pkg-config file (aobake-runtime).
install(TARGETS aobake_runtime aobake_runtime_shared EXPORT aobakeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES aobake_runtime.h aobake_runtime.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/aobake)
install(EXPORT aobakeTargets NAMESPACE aobake:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/aobake)
configure_package_config_file(aobakeConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/aobakeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/aobake)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/aobakeConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/aobakeConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/aobakeConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/aobake_functions.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/aobake)
if(AOBAKE_RUNTIME_TBB)
  set(AOBAKE_PC_REQUIRES_PRIVATE "OpenEXR Imath tbb")
else()
  set(AOBAKE_PC_REQUIRES_PRIVATE "OpenEXR Imath")
endif()
# Relocatable: the prefix is found from the .pc file's own folder (cmake --install --prefix anywhere).
file(RELATIVE_PATH AOBAKE_PC_TO_PREFIX "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
configure_file(aobake-runtime.pc.in ${CMAKE_CURRENT_BINARY_DIR}/aobake-runtime.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/aobake-runtime.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
