find_package(GTest REQUIRED)
include(GoogleTest)

# Where the third-party conformance assets live (tests skip when the folder is absent).
set(AOBAKE_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The shared folder beside the checkout")

function(aobake_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE aobake_pipeline GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    AOBAKE_SHARED_DIR="${AOBAKE_SHARED_DIR}"
    AOBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    AOBAKE_BINARY="$<TARGET_FILE:aobake>"
    $<$<BOOL:${AOBAKE_WITH_JEMALLOC}>:AOBAKE_WITH_JEMALLOC>
    $<$<BOOL:${AOBAKE_WITH_LIBDEFLATE}>:AOBAKE_WITH_LIBDEFLATE>)
  add_dependencies(${name} aobake)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

aobake_test(test_tclip)
aobake_test(test_texel_raster)
aobake_test(test_map_bake)
aobake_test(test_sampler)
aobake_test(test_gltf_reader)
aobake_test(test_cli_bake)
aobake_test(test_grid)
aobake_test(test_cli_tools)
aobake_test(test_assembly)
aobake_test(test_reference)
aobake_test(test_stiff_cases)
aobake_test(test_samples)
aobake_test(test_interrupt)
aobake_test(test_level_gltf)
aobake_test(test_unwrap)
aobake_test(test_preview)
aobake_test(test_malformed)
aobake_test(test_seams)
aobake_test(test_runtime)
aobake_test(test_farm)
aobake_test(test_thread_pinning ${PROJECT_SOURCE_DIR}/cli/thread_pinning.cpp)
# The command line's zlib functions, linked in as into the command line (cli/exr_deflate.h).
aobake_test(test_exr_deflate)
target_link_libraries(test_exr_deflate PRIVATE aobake_exr_deflate)

# Benchmarks: print figures, not run by ctest.
if(AOBAKE_BENCHMARKS)
  function(aobake_bench name)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE aobake_pipeline)
  endfunction()
  aobake_bench(bench_map_bake)
  aobake_bench(bench_grid_bake)
  aobake_bench(bench_assemble)
  aobake_bench(bench_unwrap)
  aobake_bench(bench_runtime)
  target_compile_definitions(bench_runtime PRIVATE AOBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# The installed run-time library, its CMake package and pkg-config file, and the samples/embed examples
# built out of tree against it (bit-identical maps to `aobake assemble`, incremental update after a move).
add_test(NAME RuntimeInstall.ExamplesMatchAssemble
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} $<TARGET_FILE:aobake>)
set_tests_properties(RuntimeInstall.ExamplesMatchAssemble PROPERTIES TIMEOUT 600)

# A game project's Ninja build with the installed aobake_bake_blocks / aobake_assemble_level: a no-op
# rebuild runs nothing; a touched .bin bakes one block and assembles the levels that use it.
add_test(NAME BuildSystem.NinjaRebuildsExactlyWhatChanged
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_build_system.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(BuildSystem.NinjaRebuildsExactlyWhatChanged PROPERTIES TIMEOUT 300)
