// FCL collision geometry for the shape models (FCL 0.7, double precision), for the collision and
// distance queries of the grasp and reach stages. FCL itself is not included here (it is a heavy
// header, docs/design.md "Dependencies"): include <fcl/fcl.h> (or the narrow headers) where you
// call fcl::distance.
//
// Primitives map to FCL primitives with the same conventions (centred, cylinder axis z, box full
// sides). Meshes map to fcl::BVHModel<fcl::OBBRSSd> over their triangles (a surface: FCL reports
// no collision for a mesh fully inside another, docs/design.md "Algorithms"), or to the fcl::Convex
// of their convex hull, a solid whose GJK distance is ~100x faster (docs/design.md "Algorithms").
//
// FCL gotchas this project measured (docs/design.md "Dependencies", docs/design.md "Algorithms"),
// for callers:
//  - distances between a mesh and a primitive are right, but their nearest points are not
//    (swapped for box-mesh, wrong frame for sphere-mesh): for points, use fcl_triangle_model() on
//    both sides (mesh-mesh nearest points are right);
//  - box-box distance with GST_LIBCCD is wrong (FCL issue #508): ask for GST_INDEP;
//  - GJK stops at DistanceRequest::distance_tolerance (default 1e-6): distances to a Convex were
//    off by up to 1.2e-5 m here at the default, and within 1e-6 m at 1e-10.
//
// Each call builds a new geometry (O(n log n) for meshes): build once, share the pointer. The
// geometries are immutable afterwards and may be queried from several threads.
#pragma once

#include <memory>

#include "ugrasp/shape/any_shape.hpp"

namespace fcl {
template <typename S>
class CollisionGeometry;
}  // namespace fcl

namespace ugrasp {

using FclGeometry = std::shared_ptr<fcl::CollisionGeometry<double>>;

/// How a TriangleMesh becomes FCL geometry.
enum class MeshCollisionModel {
  kTriangles,   ///< fcl::BVHModel<fcl::OBBRSSd> over the triangles: the exact surface
  kConvexHull,  ///< fcl::Convex of the vertices' convex hull: a solid, fast GJK distance
};

FclGeometry fcl_geometry(const Sphere& sphere);      ///< fcl::Sphered(r)
FclGeometry fcl_geometry(const Cylinder& cylinder);  ///< fcl::Cylinderd(r, height)
FclGeometry fcl_geometry(const Box& box);            ///< fcl::Boxd(sx, sy, sz)
/// Throws std::invalid_argument for kConvexHull when the vertices are coplanar.
FclGeometry fcl_geometry(const TriangleMesh& mesh,
                         MeshCollisionModel model = MeshCollisionModel::kTriangles);
FclGeometry fcl_geometry(const AnyShape& shape,
                         MeshCollisionModel model = MeshCollisionModel::kTriangles);

/// Any shape as an fcl::BVHModel<fcl::OBBRSSd> (the mesh-mesh route, whose nearest points FCL
/// gets right). Primitives are tessellated by FCL's generateBVHModel: the sphere with
/// `segments` meridians and segments / 2 rings, the cylinder with `segments` sides; vertices lie
/// on the true surface, so faces lie inside it by up to r (1 - cos(pi / segments)) (0.5 % of r
/// at the default 32). A mesh is used as it is.
FclGeometry fcl_triangle_model(const AnyShape& shape, int segments = 32);

}  // namespace ugrasp
