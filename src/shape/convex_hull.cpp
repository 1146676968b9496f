// TriangleMesh::convex_hull with Qhull (reentrant libqhull_r).
extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <cstdio>
#include <stdexcept>

#include "mesh_build.hpp"
#include "ugrasp/shape/triangle_mesh.hpp"

namespace ugrasp {

TriangleMesh TriangleMesh::convex_hull() const {
  const auto& v = vertices();
  if (v.size() < 4) throw std::invalid_argument("convex hull needs 4 non-coplanar vertices");
  // Centre the points: Qhull's tolerances are relative to the coordinates' magnitude.
  const Vec3 centre = bounding_box().center();
  std::vector<coordT> coords(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) coords[3 * i + k] = v[i][k] - centre[k];

  // Qhull reports errors on a FILE*; keep them off the terminal and in our exception instead.
  std::FILE* err = std::tmpfile();
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, err);
  char options[] = "qhull Qt";  // triangulated output
  const int status =
      qh_new_qhull(qh, 3, static_cast<int>(v.size()), coords.data(), False, options, nullptr, err);
  std::vector<Vec3> hull_vertices;
  std::vector<Triangle> hull_triangles;
  if (status == 0) {
    std::vector<std::int32_t> index(v.size(), -1);
    facetT* facet;
    FORALLfacets {
      if (facet->upperdelaunay) continue;
      Triangle tri{};
      int k = 0;
      vertexT *vertex, **vertexp;
      FOREACHvertex_(facet->vertices) {
        if (k == 3) break;
        const int id = qh_pointid(qh, vertex->point);
        if (index[id] < 0) {
          index[id] = static_cast<std::int32_t>(hull_vertices.size());
          hull_vertices.push_back(v[id]);
        }
        tri[k++] = index[id];
      }
      if (k != 3) continue;
      // Outward winding: agree with Qhull's outward facet normal.
      const Vec3 n(facet->normal[0], facet->normal[1], facet->normal[2]);
      const Vec3 &a = hull_vertices[tri[0]], &b = hull_vertices[tri[1]], &c = hull_vertices[tri[2]];
      if ((b - a).cross(c - a).dot(n) < 0.0) std::swap(tri[1], tri[2]);
      hull_triangles.push_back(tri);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  std::fclose(err);
  if (status != 0 || hull_triangles.empty())
    throw std::invalid_argument(source() +
                                ": no convex hull (the vertices are coplanar or too few)");
  auto data = detail::build_mesh(std::move(hull_vertices), std::move(hull_triangles),
                                 source() + " (convex hull)", MeshOptions{});
  detail::set_mesh_scale(*data, scale());
  return TriangleMesh(std::move(data), Symmetry{});
}

}  // namespace ugrasp
