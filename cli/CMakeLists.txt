add_executable(aobake main.cpp terminal.cpp cmd_bake.cpp cmd_inspect.cpp cmd_tclip.cpp cmd_assemble.cpp cmd_reference.cpp cmd_compare.cpp cmd_unwrap.cpp cmd_preview.cpp thread_pinning.cpp)
include(GNUInstallDirs)

# The command line allocates with jemalloc on transparent huge pages (its configuration is compiled in,
# cli/main.cpp): a process that builds its data once and then traces spends much of its fixed cost
# faulting in fresh 4 KiB pages (README, "Which library does what"). Linked first, so that its malloc replaces the C
# library's for every library the process loads. Not with the sanitizers, which bring their own.
option(AOBAKE_JEMALLOC "The command line allocates with jemalloc (Debian's libjemalloc-dev)" ON)
set(AOBAKE_WITH_JEMALLOC OFF PARENT_SCOPE)
if(AOBAKE_JEMALLOC AND NOT AOBAKE_SANITIZE AND NOT AOBAKE_FUZZ)
  pkg_check_modules(JEMALLOC IMPORTED_TARGET jemalloc>=5)
  if(JEMALLOC_FOUND)
    target_link_libraries(aobake PRIVATE PkgConfig::JEMALLOC)
    target_compile_definitions(aobake PRIVATE AOBAKE_WITH_JEMALLOC)
    set(AOBAKE_WITH_JEMALLOC ON PARENT_SCOPE)
  else()
    message(STATUS "jemalloc not found (libjemalloc-dev): the command line uses the C library's allocator")
  endif()
endif()

# OpenEXR's zlib calls (compress2, uncompress) answered by libdeflate (cli/exr_deflate.h): the maps are
# written in less time. Optional: without Debian's libdeflate-dev the command line keeps zlib. An object
# library, so that its definitions land in every executable that links it (the command line, and
# tests/test_exr_deflate), with what they need.
option(AOBAKE_LIBDEFLATE "The command line deflates EXR blocks with libdeflate (Debian's libdeflate-dev)" ON)
set(AOBAKE_WITH_LIBDEFLATE OFF PARENT_SCOPE)
add_library(aobake_exr_deflate OBJECT exr_deflate.cpp)
target_include_directories(aobake_exr_deflate PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(aobake PRIVATE aobake_exr_deflate)
if(AOBAKE_LIBDEFLATE)
  pkg_check_modules(LIBDEFLATE IMPORTED_TARGET libdeflate)
  if(LIBDEFLATE_FOUND)
    find_package(ZLIB REQUIRED)
    target_link_libraries(aobake_exr_deflate PUBLIC PkgConfig::LIBDEFLATE ZLIB::ZLIB)
    target_compile_definitions(aobake_exr_deflate PUBLIC AOBAKE_WITH_LIBDEFLATE)
    set(AOBAKE_WITH_LIBDEFLATE ON PARENT_SCOPE)
  else()
    message(STATUS "libdeflate not found (libdeflate-dev): EXR blocks are deflated by zlib")
  endif()
endif()

target_link_libraries(aobake PRIVATE aobake_pipeline CLI11::CLI11)
install(TARGETS aobake EXPORT aobakeToolTargets RUNTIME DESTINATION bin)
# aobake::aobake in the CMake package (for aobake_bake_blocks and aobake_assemble_level).
install(EXPORT aobakeToolTargets NAMESPACE aobake:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/aobake)
