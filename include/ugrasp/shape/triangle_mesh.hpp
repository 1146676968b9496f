// TriangleMesh: a shape model given by triangles (docs/design.md "Object frames": the file's frame
// times `scale`), with exact, sublinear closest and closest-visible point queries.
//
// Building a mesh (constructor, or io::read_triangle_mesh for mesh files, io/mesh_file.hpp):
//  - vertices are welded by position (exactly equal coordinates by default, or within
//    MeshOptions::weld_tolerance), and unreferenced vertices are dropped;
//  - degenerate triangles (a repeated vertex after welding, or zero area up to
//    MeshOptions::degenerate_relative_area) are dropped and counted in report();
//  - triangles are oriented consistently across manifold edges, and each connected patch is
//    flipped if its signed volume is negative (outward normals; see report() for what was done);
//  - an empty mesh, a mesh without triangles, an index out of range or a non-finite coordinate
//    throws ugrasp::InputError naming the source (file) and the vertex or triangle index.
//
// Queries: closest() and closest_visible() are exact (the closest point over all triangles, or
// over the triangles facing the viewpoint) and sublinear: an 8-wide bounding-volume hierarchy of
// boxes, branch and bound, nodes culled when their normals all face away from the viewpoint, and
// for small meshes a grid of candidate lists around it (docs/shapes.md). Visibility is per
// triangle: triangle t is visible from v iff n_t . (v - a_t) > 0 with a_t its first vertex
// (docs/design.md "Visibility"; exact for convex meshes, the paper's approximation otherwise). The
// normal returned with a point is the face normal of the triangle it lies on; on an edge or vertex
// shared by several triangles at the same distance it is the first one found (deterministic).
//
// Lifetime and thread-safety: a TriangleMesh is an immutable value with shared, reference-counted
// geometry, so copies are cheap (AnyShape holds one by value) and const queries may run from any
// number of threads at once.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ugrasp/shape/shape.hpp"

namespace ugrasp {

namespace detail {
struct MeshData;  // src/shape/triangle_mesh.cpp
}

/// Tunables of mesh construction.
struct MeshOptions {
  /// Vertices closer than this (m, after scaling) are merged. 0 merges only identical
  /// coordinates, which is what STL/PLY/OBJ writers produce for shared corners. Range [0, a
  /// fraction of the smallest feature size).
  double weld_tolerance = 0.0;
  /// A triangle whose doubled area |ab x ac| is at most this times its longest squared edge is
  /// degenerate (collinear to ~1e-10 relative) and dropped. Range [0, 1e-6].
  double degenerate_relative_area = 1e-10;
  /// Make the orientation consistent and outward (otherwise keep the file's winding).
  bool orient = true;
  /// Largest number of triangles in a BVH leaf. Range [1, 8] (a leaf is one 8-lane packet); 8
  /// measured fastest (docs/shapes.md).
  int leaf_size = 8;
  /// Test the BVH's 8 lanes with one AVX instruction on CPUs that have AVX (else with two SSE
  /// ones). The answers are the same either way (docs/shapes.md "BVH"); false is for comparing.
  bool wide_simd = true;
  /// For meshes of up to 1024 triangles, also precompute a grid of candidate triangles around
  /// the surface (the bounding box grown by 15 %) that answers most near-surface queries
  /// without the tree (2-3x fewer instructions; for the 152-triangle horse 0.85 MB and ~15 ms
  /// to build on one core, built in parallel; docs/shapes.md "Candidate grid"). Exact either
  /// way.
  bool candidate_grid = true;
  /// Coarser grid levels beyond the fine one, out to 1.5 and 3 bounding radii (with
  /// candidate_grid). Range [0, 2]; default 0. They halve the instructions of far queries
  /// (horse spread 2354 -> 1204) but cost ~7 MB and 0.15-0.2 s of build for the horse, and in the
  /// pose estimator the extra cache misses ate the gain (docs/shapes.md): for many far queries
  /// on a mesh built once.
  int outer_grid_levels = 0;
};

/// What construction found and did.
struct MeshReport {
  std::size_t input_vertices = 0;
  std::size_t input_triangles = 0;
  std::size_t vertices = 0;              ///< after welding and dropping unreferenced ones
  std::size_t triangles = 0;             ///< after dropping degenerate ones
  std::size_t degenerate_triangles = 0;  ///< dropped
  std::size_t unreferenced_vertices = 0;
  std::size_t flipped_triangles = 0;      ///< winding reversed to make normals consistent/outward
  std::size_t patches = 0;                ///< groups of triangles connected through manifold edges
  std::size_t boundary_edges = 0;         ///< edges with one triangle (holes, open surfaces)
  std::size_t non_manifold_edges = 0;     ///< edges with more than two triangles
  std::size_t orientation_conflicts = 0;  ///< manifold edges left inconsistent (non-orientable)
  /// Watertight: every edge has exactly two triangles.
  bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0; }
  /// One line for logs, e.g. "12 triangles, 8 vertices, closed, 0 degenerate dropped".
  std::string summary() const;
};

/// A point found by a mesh query, with the (post-cleaning) index of its triangle.
struct MeshHit {
  SurfacePoint surface;
  std::int32_t triangle = -1;
};

class TriangleMesh {
 public:
  using Triangle = std::array<std::int32_t, 3>;

  /// Builds (welds, cleans, orients, indexes) a mesh. `source` names it in error messages
  /// (the file path for io::read_triangle_mesh). `source_scale` is the factor the caller
  /// already applied to the source's coordinates, reported by scale() (> 0, finite; otherwise
  /// std::invalid_argument naming "scale"). Throws InputError (see the file comment).
  TriangleMesh(std::vector<Vec3> vertices, std::vector<Triangle> triangles, std::string source = "",
               const MeshOptions& options = {}, double source_scale = 1.0);

  // --- the Shape concept ---------------------------------------------------------------------
  SurfacePoint closest(const Vec3& q) const { return closest_hit(q).surface; }
  /// found = false when no triangle faces the viewpoint (e.g. inside a closed mesh).
  SurfacePoint closest_visible(const Vec3& q, const Vec3& viewpoint) const {
    return closest_visible_hit(q, viewpoint).surface;
  }
  /// Uniform by area: a triangle with probability proportional to its area, then a uniform point
  /// in it; the normal is its face normal.
  SurfacePoint sample_surface(Rng& rng) const;
  double area() const;
  /// Farthest vertex from the frame origin.
  double bounding_radius() const;
  Eigen::AlignedBox3d bounding_box() const;
  /// Identity only unless given with with_symmetry() (symmetries of meshes are not detected).
  const Symmetry& symmetry() const { return symmetry_; }

  // --- the same queries with the triangle index ----------------------------------------------
  MeshHit closest_hit(const Vec3& q) const;
  MeshHit closest_visible_hit(const Vec3& q, const Vec3& viewpoint) const;

  // --- derived meshes --------------------------------------------------------------------------
  /// The same mesh with every coordinate multiplied by `factor` (> 0, finite; otherwise
  /// std::invalid_argument naming "scale").
  TriangleMesh scaled(double factor) const;
  /// The same geometry with a declared symmetry group (the caller vouches for it).
  TriangleMesh with_symmetry(Symmetry symmetry) const;
  /// The convex hull of the vertices as a closed, outward, triangulated mesh (Qhull; coplanar
  /// hull facets are split into triangles). Throws std::invalid_argument when the vertices are
  /// coplanar (no solid hull). The source name gets a " (convex hull)" suffix.
  TriangleMesh convex_hull() const;

  // --- geometry after cleaning -----------------------------------------------------------------
  const std::vector<Vec3>& vertices() const;
  const std::vector<Triangle>& triangles() const;  ///< outward winding (counter-clockwise)
  const std::vector<Vec3>& face_normals() const;   ///< unit, outward
  std::size_t num_triangles() const;
  /// Enclosed volume (m^3) by the divergence theorem; meaningful when report().closed().
  double volume() const;
  const MeshReport& report() const;
  /// The file (or name) it came from, and the scale applied to that file's coordinates.
  const std::string& source() const;
  double scale() const;

  // --- diagnostics of the query index (docs/shapes.md "Candidate grid") ----------------------
  /// The candidate-grid level whose cell list answers queries at q first (0: the finest, around
  /// the surface; 1, 2: coarser ones reaching 1.5 and 3 radii out), or -1 when the tree does.
  int candidate_grid_level(const Vec3& q) const;
  /// Bytes held by the query index (tree, triangle copies, candidate grid).
  std::size_t index_bytes() const;
  /// Whether queries test 8 lanes per AVX instruction (MeshOptions::wide_simd and a CPU with
  /// AVX) rather than per two SSE ones.
  bool uses_avx() const;

 private:
  TriangleMesh(std::shared_ptr<const detail::MeshData> data, Symmetry symmetry)
      : data_(std::move(data)), symmetry_(std::move(symmetry)) {}

  std::shared_ptr<const detail::MeshData> data_;
  Symmetry symmetry_;
};

/// Mesh queries cost 0.1–2 µs, a bounding-box distance a few ns.
template <>
inline constexpr bool kCostlyQueries<TriangleMesh> = true;

}  // namespace ugrasp
