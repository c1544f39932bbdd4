add_executable(aobake main.cpp terminal.cpp cmd_bake.cpp cmd_inspect.cpp cmd_tclip.cpp cmd_assemble.cpp cmd_reference.cpp cmd_compare.cpp cmd_unwrap.cpp cmd_preview.cpp)
include(GNUInstallDirs)
target_link_libraries(aobake PRIVATE aobake_pipeline CLI11::CLI11)
install(TARGETS aobake EXPORT aobakeToolTargets RUNTIME DESTINATION bin)
# aobake::aobake in the CMake package (for aobake_bake_blocks and aobake_assemble_level).
install(EXPORT aobakeToolTargets NAMESPACE aobake:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/aobake)
