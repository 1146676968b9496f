// Private: the bounding-volume hierarchy behind TriangleMesh's exact point queries.
//
// A binary tree of axis-aligned boxes over the triangles, built top-down with a binned surface-area
// heuristic, stored depth-first (left child = node + 1) with triangles reordered so each leaf owns
// a contiguous range. Each node also stores a cone bounding its triangles' normals and a
// plane-offset term, from which a bound on max_t n_t . (v - a_t) decides that no triangle below it
// faces the viewpoint v (docs/shapes.md "BVH").
//
// Immutable after build(); queries are const and thread-safe.
#pragma once

#include <cstdint>
#include <vector>

#include "ugrasp/shape/triangle_mesh.hpp"

namespace ugrasp::detail {

/// A triangle prepared for closest-point tests: corner a, edges ab and ac, unit normal n, and the
/// edge dot products the region test (Ericson, Real-Time Collision Detection, 5.1.5) reuses.
struct BvhTriangle {
  Vec3 a, ab, ac, n;
  double ab2, ab_ac, ac2;
  std::int32_t face;  // index into MeshData::triangles
};

struct BvhNode {
  Vec3 lo, hi;  // box
  // Normal cone: every face normal n below satisfies n . axis >= cos_half. cos_half = -1 means
  // "any direction" (the node is never culled).
  Vec3 axis;
  double cos_half = -1.0, sin_half = 0.0;
  // max over triangles t below of n_t . (centre - a_t), centre = (lo + hi) / 2.
  double plane_slack = 0.0;
  std::int32_t index = 0;  // leaf: first triangle; inner node: right child (left is this + 1)
  std::int32_t count = 0;  // > 0: a leaf with `count` triangles
};

class Bvh {
 public:
  void build(const std::vector<Vec3>& vertices, const std::vector<TriangleMesh::Triangle>& tris,
             const std::vector<Vec3>& normals, int leaf_size);

  MeshHit closest(const Vec3& q) const;
  /// Over the triangles with n . (v - a) > 0; triangle = -1 and found = false if there is none.
  MeshHit closest_visible(const Vec3& q, const Vec3& viewpoint) const;

  std::size_t node_count() const { return nodes_.size(); }
  int depth() const { return depth_; }

 private:
  friend struct BvhBuilder;
  /// True when no triangle below `node` can face v (conservative: never culls a visible one).
  bool culled(const BvhNode& node, const Vec3& viewpoint) const;

  std::vector<BvhNode> nodes_;
  std::vector<BvhTriangle> tris_;  // in leaf order
  int depth_ = 0;
};

}  // namespace ugrasp::detail
