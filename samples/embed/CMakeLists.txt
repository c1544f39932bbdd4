# Out-of-tree examples that link the installed run-time library:
#   cmake -S samples/embed -B build-embed -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-embed
cmake_minimum_required(VERSION 3.16)
project(aobake_embed LANGUAGES C CXX)
find_package(aobake 0.1 CONFIG REQUIRED)
add_executable(embed_c embed.c)
set_property(TARGET embed_c PROPERTY C_STANDARD 99)
target_link_libraries(embed_c PRIVATE aobake::runtime)
add_executable(embed_cpp embed.cpp)
set_property(TARGET embed_cpp PROPERTY CXX_STANDARD 17)
target_link_libraries(embed_cpp PRIVATE aobake::runtime)
