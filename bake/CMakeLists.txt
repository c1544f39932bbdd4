# One subfolder per library; each depends only on those before it:
#   runtime  (aobake_runtime: the assembly an engine embeds; OpenEXR, optional TBB; no Embree/OpenMesh/CGAL)
#   trace    (aobake_trace: the ray-traced bakes, Embree)        -> runtime
#   uv       (aobake_uv: UV generation, CGAL)                    -> trace, formats
#   pipeline (aobake_pipeline: the file-to-file steps of the CLI) -> all of the above
# formats/ (glTF, PNG, reports: aobake_formats) depends on runtime only.
add_subdirectory(runtime)
if(NOT AOBAKE_RUNTIME_ONLY)
  add_subdirectory(trace)
  add_subdirectory(uv)
  add_subdirectory(pipeline)
endif()
