# libFuzzer targets for the readers (scripts/fuzz.sh builds and runs them). Each target feeds arbitrary
# bytes to a reader's from-memory entry point; only aobake::Error may come out.
# Configure with clang and -DAOBAKE_FUZZ=ON (and -DAOBAKE_SANITIZE=ON for ASan + UBSan).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "AOBAKE_FUZZ needs clang (libFuzzer): configure with CC=clang-14 CXX=clang++-14")
endif()

# The readers must carry coverage instrumentation for libFuzzer to steer by (the targets' own code is
# only the call). These libraries are built this way only in a fuzzing build folder.
foreach(lib aobake_formats aobake_runtime_objects)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

foreach(name fuzz_gltf fuzz_layout fuzz_grid)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE aobake_formats)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
