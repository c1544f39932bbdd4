find_package(CGAL REQUIRED)
find_package(Eigen3 3.1 REQUIRED NO_MODULE)
add_library(aobake_uv STATIC
  uv_unwrap.cpp
  uv_lscm.cpp
)
target_link_libraries(aobake_uv PUBLIC aobake_trace aobake_formats PRIVATE CGAL::CGAL Eigen3::Eigen)
set_source_files_properties(uv_lscm.cpp PROPERTIES COMPILE_DEFINITIONS CGAL_EIGEN3_ENABLED)
