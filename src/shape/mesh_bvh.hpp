// Private: the bounding-volume hierarchy behind TriangleMesh's exact point queries.
//
// A 4-wide tree of axis-aligned boxes (built as a binary tree with a binned surface-area heuristic,
// then collapsed to 4 children per node) whose leaves are packets of up to 4 triangles. Both levels
// are evaluated in single precision, 4 lanes at a time and without branches: a node bounds the
// distance to its 4 children's boxes (and, for closest-visible queries, proves children
// back-facing from bounds on their normals); a leaf computes the 4 triangles' distances. All of it
// is only a filter: every float bound is compared with a tolerance larger than its rounding error,
// and each surviving triangle is measured again in double precision, so the answer is exactly the
// brute-force one (docs/shapes.md "BVH").
//
// Immutable after build(); queries are const and thread-safe.
#pragma once

#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "ugrasp/shape/triangle_mesh.hpp"

namespace ugrasp::detail {

/// A triangle in double precision for the exact test: corner a, edges ab and ac, unit normal n,
/// and the edge dot products the region test (Ericson, Real-Time Collision Detection, 5.1.5)
/// reuses.
struct BvhTriangle {
  Vec3 a, ab, ac, n;
  double ab2, ab_ac, ac2;
  std::int32_t face;  // index into MeshData::triangles
};

/// Four triangles, structure of arrays [axis][lane], single precision, for the branch-free
/// distance filter: corner a, edges ab and ac, unit normal n, the gradients g_b, g_c of the
/// barycentric coordinates of b and c (so q projects to a + s ab + t ac with s = g_b . (q - a),
/// t = g_c . (q - a)), and the inverse squared lengths of ab, ac, bc. Unused lanes are zero; the
/// leaf's child code says which lanes are used.
struct alignas(64) TrianglePacket {
  alignas(16) float a[3][4];
  alignas(16) float ab[3][4];
  alignas(16) float ac[3][4];
  alignas(16) float n[3][4];
  alignas(16) float g_b[3][4];
  alignas(16) float g_c[3][4];
  alignas(16) float inv_len2[3][4];  // ab, ac, bc
};

/// Four children, structure of arrays [axis][child]. An unused slot has a box at FLT_MAX, whose
/// squared distance overflows to +inf, so no query reaches it.
struct alignas(64) BvhNode4 {
  alignas(16) float lo[3][4];
  alignas(16) float hi[3][4];
  // Bounds of the components of the child's face normals, a centre point (the box centre), and
  // slack >= max_t n_t . (centre - a_t).
  alignas(16) float nlo[3][4];
  alignas(16) float nhi[3][4];
  alignas(16) float centre[3][4];
  alignas(16) float slack[4];
  // >= 0: an inner node; < 0 (and != kEmpty): a leaf, ~(packet * 16 + mask of the lanes used);
  // kEmpty: no child.
  std::int32_t child[4];
};

/// The candidate grid (small meshes only), in levels: for a cell, the triangles sorted by a lower
/// bound on their distance from the cell's centre c, and `reach`, a lower bound on that distance
/// for every triangle not listed. For a query q in the cell, d(q, t) >= d(c, t) - |q - c|.
struct GridEntry {
  std::uint16_t tri;    // index into Bvh::tris_ (grids are built for small meshes only)
  std::uint16_t lower;  // lower bound of d(c, t), in units of GridLevel::unit, rounded down
};
struct GridCell {
  std::uint32_t first = 0;
  std::uint32_t count = 0;  // 0: no list (the next level, or the tree, answers)
  float reach = 0.0f;
};
/// One level: cells of side h from origin, n per axis, x fastest, over a box; level 0 is the
/// finest, around the surface, and each further one is coarser and reaches farther out.
struct GridLevel {
  Vec3 origin = Vec3::Zero();
  double h = 0.0;
  double unit = 0.0;  // of GridEntry::lower: h / 256
  int n[3] = {0, 0, 0};
  std::vector<GridCell> cells;
};

class Bvh {
 public:
  static constexpr std::int32_t kEmpty = std::numeric_limits<std::int32_t>::min();

  /// leaf_size: triangles per leaf, clamped to [1, 4] (a leaf is one packet). grid: also build
  /// the candidate grid (meshes up to kGridMaxTriangles triangles), with `outer_grid_levels`
  /// coarser levels (0-2) beyond the fine one.
  void build(const std::vector<Vec3>& vertices, const std::vector<TriangleMesh::Triangle>& tris,
             const std::vector<Vec3>& normals, int leaf_size, bool grid, int outer_grid_levels);

  MeshHit closest(const Vec3& q) const;
  /// Over the triangles with n . (v - a) > 0; triangle = -1 and found = false if there is none.
  MeshHit closest_visible(const Vec3& q, const Vec3& viewpoint) const;

  std::size_t node_count() const { return nodes_.size(); }
  /// The candidate grid's levels, finest first (empty: no grid), and its list entries.
  const std::vector<GridLevel>& grid_levels() const { return grid_; }
  std::size_t grid_entries() const { return entries_.size(); }
  /// The grid level whose list answers queries at q, or -1 (the tree answers).
  int grid_level_of(const Vec3& q) const;
  /// Bytes of the tree, the triangles and the grid.
  std::size_t memory_bytes() const;
  int depth() const { return depth_; }

 private:
  friend struct BvhBuilder;
  template <bool kVisible>
  MeshHit query(const Vec3& q, const Vec3& viewpoint, double best2, int best_tri,
                const Vec3& best_offset) const;
  template <bool kVisible>
  MeshHit grid_query(const Vec3& q, const Vec3& viewpoint) const;
  void build_grid(int outer_levels);
  void build_grid_level(const Eigen::AlignedBox3d& box, double cells, int max_entries,
                        double max_nearest, double extra);
  // The listed cell of `level` holding q (nullptr if none), and its centre.
  const GridCell* grid_cell(const GridLevel& level, const Vec3& q, Vec3* centre) const;
  void collect_within(const Vec3& c, double radius,
                      std::vector<std::pair<double, std::uint32_t>>& out) const;

  std::vector<BvhNode4> nodes_;
  std::vector<TrianglePacket> packets_;
  std::vector<BvhTriangle> tris_;  // 4 per packet, in packet order (unused lanes are zero)
  double extent_ = 0.0;            // largest |coordinate| of any box: scales the float tolerances
  int depth_ = 0;
  std::vector<GridLevel> grid_;  // candidate grid levels, finest first
  std::vector<GridEntry> entries_;
};

}  // namespace ugrasp::detail
