// LSCM through CGAL: see uv_lscm.h.
#include "bake/uv/uv_lscm.h"

#include <cmath>

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/Error_code.h>
#include <CGAL/Surface_mesh_parameterization/LSCM_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

namespace aobake {

bool lscmParameterize(const std::vector<glm::dvec3>& pos, const std::vector<glm::uvec3>& tris,
                      std::vector<glm::dvec2>& uv) {
  using Kernel = CGAL::Simple_cartesian<double>;
  using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
  using VD = Mesh::Vertex_index;
  namespace SMP = CGAL::Surface_mesh_parameterization;
  if (tris.empty() || pos.size() < 3) return false;
  Mesh mesh;
  std::vector<VD> vd(pos.size());
  for (size_t i = 0; i < pos.size(); ++i) vd[i] = mesh.add_vertex(Kernel::Point_3(pos[i].x, pos[i].y, pos[i].z));
  for (const auto& t : tris) {
    if (t.x >= pos.size() || t.y >= pos.size() || t.z >= pos.size()) return false;
    if (mesh.add_face(vd[t.x], vd[t.y], vd[t.z]) == Mesh::null_face()) return false;
  }
  Mesh::Halfedge_index border = Mesh::null_halfedge();
  for (auto h : mesh.halfedges())
    if (mesh.is_border(h)) {
      border = h;
      break;
    }
  if (border == Mesh::null_halfedge()) return false;
  auto uvmap = mesh.add_property_map<VD, Kernel::Point_2>("v:uv", Kernel::Point_2(0, 0)).first;
  SMP::LSCM_parameterizer_3<Mesh> lscm;
  SMP::Error_code err;
  try {
    err = SMP::parameterize(mesh, lscm, border, uvmap);
  } catch (...) {
    return false;
  }
  if (err != SMP::OK) return false;
  uv.resize(pos.size());
  for (size_t i = 0; i < pos.size(); ++i) {
    Kernel::Point_2 p = uvmap[vd[i]];
    uv[i] = glm::dvec2(p.x(), p.y());
    if (!std::isfinite(uv[i].x) || !std::isfinite(uv[i].y)) return false;
  }
  return true;
}

}  // namespace aobake
