# aobake: ambient-occlusion baking for modular game content (see README.md and ../shared/DESIGN.md).
cmake_minimum_required(VERSION 3.20)
project(aobake VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(AOBAKE_TESTS "Build the tests" ON)
option(AOBAKE_BENCHMARKS "Build the benchmarks" ON)
option(AOBAKE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (clang)" OFF)
option(AOBAKE_FUZZ "Build libFuzzer targets (clang)" OFF)

if(AOBAKE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(PkgConfig REQUIRED)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(Imath REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)
# Debian's OpenImageIOConfig.cmake points at missing paths: use its pkg-config file instead.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

add_definitions(-DAOBAKE_VERSION="${PROJECT_VERSION}")

add_subdirectory(bake)
add_subdirectory(formats)
add_subdirectory(cli)
if(AOBAKE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
