add_executable(aobake main.cpp terminal.cpp cmd_bake.cpp cmd_inspect.cpp cmd_tclip.cpp cmd_assemble.cpp cmd_reference.cpp cmd_compare.cpp cmd_unwrap.cpp cmd_preview.cpp)
target_link_libraries(aobake PRIVATE aobake_pipeline CLI11::CLI11)
install(TARGETS aobake RUNTIME DESTINATION bin)
