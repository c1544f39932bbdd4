// Least Squares Conformal Maps (Lévy et al. 2002) for one chart, through CGAL's
// Surface_mesh_parameterization (LSCM_parameterizer_3 with its default Two_vertices_parameterizer_3 and
// Eigen's SimplicialLDLT). CGAL lives in uv_lscm.cpp only (it compiles slowly).
#pragma once

#include <vector>

#include <glm/glm.hpp>

namespace aobake {

// pos: the chart's vertices; tris: its triangles (indices into pos, counter-clockwise seen from the
// front). The chart must be a connected, manifold topological disk. Writes one UV per vertex (arbitrary
// scale, rotation and possibly mirrored: the caller normalizes). Returns false when CGAL refuses the mesh
// (a face that cannot be added: non-manifold) or the solve fails.
bool lscmParameterize(const std::vector<glm::dvec3>& pos, const std::vector<glm::uvec3>& tris,
                      std::vector<glm::dvec2>& uv);

}  // namespace aobake
