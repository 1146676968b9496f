// Private: ray intersection with a triangle mesh for the renderer. A binary bounding-volume
// hierarchy (boxes split at the median centroid of their longest axis, leaves of up to 4
// triangles) over the mesh's cleaned triangles, traversed nearest child first; each triangle is
// tested exactly in double precision (Möller & Trumbore, "Fast, minimum storage ray/triangle
// intersection", J. Graphics Tools 1997). The mesh's own distance-query tree (src/shape) answers
// closest-point queries only, not rays.
//
// Immutable after construction; intersect() is const and thread-safe.
#pragma once

#include <cstdint>
#include <vector>

#include "ugrasp/shape/triangle_mesh.hpp"

namespace ugrasp::render::detail {

class RayMesh {
 public:
  explicit RayMesh(const TriangleMesh& mesh);

  /// Nearest hit with t in (t_min, t_max) of the ray o + t d (mesh frame): true, t and the
  /// triangle's outward unit normal. Back faces count (the mesh may be open).
  bool intersect(const Vec3& o, const Vec3& d, double t_min, double t_max, double& t,
                 Vec3& normal) const;

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    std::int32_t left = -1, right = -1;  // children, or -1 for a leaf
    std::int32_t first = 0, count = 0;   // leaf: order_[first, first + count)
  };
  std::int32_t build(std::int32_t first, std::int32_t count);

  std::vector<Vec3> a_, ab_, ac_, n_;
  std::vector<Vec3> centroid_;
  std::vector<std::int32_t> order_;
  std::vector<Node> nodes_;
};

}  // namespace ugrasp::render::detail
