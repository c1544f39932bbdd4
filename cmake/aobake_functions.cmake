# Build-system functions for game projects (installed with aobake's CMake package; find_package(aobake
# CONFIG) includes this file). Each block is one build edge with the depfile `aobake bake --depfile`
# writes, so Ninja and Make rebuild exactly what changed: a block whose glTF, buffers or images changed
# is baked again, and the levels whose layouts use it are assembled again (incrementally, with
# `--previous`); a deleted output is made again; a no-op build runs nothing.
#
#   aobake_bake_blocks(<target> OUTPUT_DIR <dir> BLOCKS <file.gltf|file.glb>... [OPTIONS <bake options>...] [ALL])
#     One `aobake bake FILE -o DIR --depfile ...` per block (outputs DIR/NAME.bake.json, maps, grid).
#     OPTIONS go to every bake (e.g. --resolution 512 --samples 256 --grid 32). The target's property
#     AOBAKE_REPORTS lists the NAME.bake.json files.
#
#   aobake_assemble_level(<target> LAYOUT <layout.json> OUTPUT_DIR <dir> [BLOCKS <bake targets>...]
#                         [OPTIONS <assemble options>...] [ALL])
#     `aobake assemble LAYOUT -o DIR --previous DIR/manifest.json --depfile ...` (outputs DIR/manifest.json
#     and the maps). BLOCKS names the aobake_bake_blocks targets whose reports the layout refers to: they
#     are built first (an order-only dependency), and the depfile makes the level depend on exactly the
#     reports, maps and grids its assembly read, so a block only other levels use leaves it alone.
#
# The aobake executable: AOBAKE_EXECUTABLE if set, else the package's aobake::aobake, else `aobake` on PATH.
# Needs CMake 3.20 (DEPFILE with every generator; depfile paths per policy CMP0116).

function(_aobake_executable out)
  if(AOBAKE_EXECUTABLE)
    set(${out} "${AOBAKE_EXECUTABLE}" PARENT_SCOPE)
  elseif(TARGET aobake::aobake)
    set(${out} "$<TARGET_FILE:aobake::aobake>" PARENT_SCOPE)
  else()
    find_program(_aobake_found aobake)
    if(NOT _aobake_found)
      message(FATAL_ERROR "aobake: no aobake executable (set AOBAKE_EXECUTABLE, or install aobake with its command line)")
    endif()
    set(${out} "${_aobake_found}" PARENT_SCOPE)
  endif()
endfunction()

function(aobake_bake_blocks target)
  cmake_parse_arguments(PARSE_ARGV 1 A "ALL" "OUTPUT_DIR" "BLOCKS;OPTIONS")
  if(NOT A_OUTPUT_DIR OR NOT A_BLOCKS)
    message(FATAL_ERROR "aobake_bake_blocks(${target}): OUTPUT_DIR and BLOCKS are required")
  endif()
  _aobake_executable(exe)
  get_filename_component(dir "${A_OUTPUT_DIR}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_BINARY_DIR}")
  cmake_policy(PUSH)
  cmake_policy(SET CMP0116 NEW)
  set(reports)
  foreach(block IN LISTS A_BLOCKS)
    get_filename_component(file "${block}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    get_filename_component(name "${file}" NAME_WLE)  # aobake's block name: the file stem
    set(report "${dir}/${name}.bake.json")
    set(outputs "${report}" "${dir}/${name}.ao.exr" "${dir}/${name}.ao.png" "${dir}/${name}.position.exr"
                "${dir}/${name}.normal.exr")
    if(NOT "--no-grid" IN_LIST A_OPTIONS)
      list(APPEND outputs "${dir}/${name}.grid.exr")
    endif()
    if("--error-map" IN_LIST A_OPTIONS)
      list(APPEND outputs "${dir}/${name}.error.exr")
    endif()
    if("--unwrap" IN_LIST A_OPTIONS)
      list(APPEND outputs "${dir}/${name}.unwrapped.glb")
    endif()
    add_custom_command(OUTPUT ${outputs}
      COMMAND "${exe}" bake "${file}" -o "${dir}" --depfile "${dir}/${name}.d" -q ${A_OPTIONS}
      DEPENDS "${file}"
      DEPFILE "${dir}/${name}.d"
      COMMENT "aobake: baking ${name}"
      VERBATIM)
    list(APPEND reports "${report}")
  endforeach()
  cmake_policy(POP)
  set(all)
  if(A_ALL)
    set(all ALL)
  endif()
  add_custom_target(${target} ${all} DEPENDS ${reports})
  set_property(TARGET ${target} PROPERTY AOBAKE_REPORTS "${reports}")
endfunction()

function(aobake_assemble_level target)
  cmake_parse_arguments(PARSE_ARGV 1 A "ALL" "LAYOUT;OUTPUT_DIR" "BLOCKS;OPTIONS")
  if(NOT A_LAYOUT OR NOT A_OUTPUT_DIR)
    message(FATAL_ERROR "aobake_assemble_level(${target}): LAYOUT and OUTPUT_DIR are required")
  endif()
  _aobake_executable(exe)
  get_filename_component(layout "${A_LAYOUT}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  get_filename_component(dir "${A_OUTPUT_DIR}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_BINARY_DIR}")
  get_filename_component(name "${layout}" NAME_WLE)
  foreach(t IN LISTS A_BLOCKS)
    get_target_property(r ${t} AOBAKE_REPORTS)
    if(NOT r)
      message(FATAL_ERROR "aobake_assemble_level(${target}): ${t} is not an aobake_bake_blocks target")
    endif()
  endforeach()
  cmake_policy(PUSH)
  cmake_policy(SET CMP0116 NEW)
  add_custom_command(OUTPUT "${dir}/manifest.json"
    COMMAND "${exe}" assemble "${layout}" -o "${dir}" --previous "${dir}/manifest.json" --depfile "${dir}/manifest.d"
            -q ${A_OPTIONS}
    DEPENDS "${layout}"
    DEPFILE "${dir}/manifest.d"
    COMMENT "aobake: assembling ${name}"
    VERBATIM)
  cmake_policy(POP)
  set(all)
  if(A_ALL)
    set(all ALL)
  endif()
  add_custom_target(${target} ${all} DEPENDS "${dir}/manifest.json")
  if(A_BLOCKS)
    add_dependencies(${target} ${A_BLOCKS})
  endif()
endfunction()
