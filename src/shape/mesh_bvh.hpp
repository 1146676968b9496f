// Private: the bounding-volume hierarchy behind TriangleMesh's exact point queries.
//
// An 8-wide tree of axis-aligned boxes (built as a binary tree with a binned surface-area
// heuristic, then collapsed to 8 children per node) whose leaves are packets of up to 8 triangles.
// Both levels are evaluated in single precision, 8 lanes at a time and without branches: a node
// bounds the distance to its 8 children's boxes (and, for closest-visible queries, proves children
// back-facing from bounds on their normals); a leaf computes the 8 triangles' distances. All of it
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

/// Lanes per SIMD test: a leaf packet holds up to 8 triangles and a node up to 8 children, tested
/// 8 at a time (one AVX register, or two SSE ones on CPUs without AVX: the same float operations
/// lane by lane, so both give the same candidates, in the same order).
inline constexpr int kLanes = 8;

/// Eight triangles, structure of arrays [axis][lane], single precision, for the branch-free
/// distance filter: corner a, edges ab and ac, unit normal n, the gradients g_b, g_c of the
/// barycentric coordinates of b and c (so q projects to a + s ab + t ac with s = g_b . (q - a),
/// t = g_c . (q - a)), and the inverse squared lengths of ab, ac, bc. Unused lanes are zero; the
/// leaf's child code says which lanes are used.
struct alignas(64) TrianglePacket {
  alignas(32) float a[3][kLanes];
  alignas(32) float ab[3][kLanes];
  alignas(32) float ac[3][kLanes];
  alignas(32) float n[3][kLanes];
  alignas(32) float g_b[3][kLanes];
  alignas(32) float g_c[3][kLanes];
  alignas(32) float inv_len2[3][kLanes];  // ab, ac, bc
};

/// Eight children, structure of arrays [axis][child]. An unused slot has a box at FLT_MAX, whose
/// squared distance overflows to +inf, so no query reaches it.
struct alignas(64) BvhNode8 {
  alignas(32) float lo[3][kLanes];
  alignas(32) float hi[3][kLanes];
  // Bounds of the components of the child's face normals, a centre point (the box centre), and
  // slack >= max_t n_t . (centre - a_t).
  alignas(32) float nlo[3][kLanes];
  alignas(32) float nhi[3][kLanes];
  alignas(32) float centre[3][kLanes];
  alignas(32) float slack[kLanes];
  // >= 0: an inner node; < 0 (and != kEmpty): a leaf, ~(packet * 256 + mask of the lanes used);
  // kEmpty: no child.
  std::int32_t child[kLanes];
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

  /// leaf_size: triangles per leaf, clamped to [1, kLanes] (a leaf is one packet). grid: also
  /// build the candidate grid (meshes up to kGridMaxTriangles triangles), with
  /// `outer_grid_levels` coarser levels (0-2) beyond the fine one. wide_simd: test the 8 lanes
  /// with one AVX instruction where the CPU has AVX (otherwise, or if false, two SSE ones).
  void build(const std::vector<Vec3>& vertices, const std::vector<TriangleMesh::Triangle>& tris,
             const std::vector<Vec3>& normals, int leaf_size, bool grid, int outer_grid_levels,
             bool wide_simd);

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
  /// Whether queries use the AVX kernels.
  bool uses_avx() const { return avx_; }

  // For the query kernels (mesh_bvh_query.inc).
  const std::vector<BvhNode8>& nodes() const { return nodes_; }
  const std::vector<TrianglePacket>& packets() const { return packets_; }
  const std::vector<BvhTriangle>& tris() const { return tris_; }
  const std::vector<GridEntry>& entries() const { return entries_; }
  double extent() const { return extent_; }
  /// The listed cell of `level` holding q (nullptr if none), and its centre.
  const GridCell* grid_cell(const GridLevel& level, const Vec3& q, Vec3* centre) const;

 private:
  friend struct BvhBuilder;
  void build_grid(int outer_levels);
  void build_grid_level(const Eigen::AlignedBox3d& box, double cells, int max_entries,
                        double max_nearest, double extra);
  void collect_within(const Vec3& c, double radius,
                      std::vector<std::pair<double, std::uint32_t>>& out) const;

  std::vector<BvhNode8> nodes_;
  std::vector<TrianglePacket> packets_;
  std::vector<BvhTriangle> tris_;  // kLanes per packet, in packet order (unused lanes are zero)
  double extent_ = 0.0;            // largest |coordinate| of any box: scales the float tolerances
  int depth_ = 0;
  bool avx_ = false;
  std::vector<GridLevel> grid_;  // candidate grid levels, finest first
  std::vector<GridEntry> entries_;
};

}  // namespace ugrasp::detail
