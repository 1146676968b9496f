// Exact distance from a segment to a triangle mesh's surface, for the closing simulation's
// capsule–mesh queries (a capsule's distance is the segment's minus its radius). Private to
// src/grasp/.
//
// Why not FCL: FCL answers a capsule against a BVHModel with one GJK run per leaf triangle it
// cannot cull with its OBBRSS bounds; on the 152-triangle horse that was 80 % of the grasp
// stage's time (docs/grasp.md, "The horse: mesh distances in closed form"). Here the
// segment–triangle distance is in closed form (the minimum is attained at a segment end point
// against the triangle, or at the segment against one of the three edges, unless the segment
// pierces the triangle), and a binary tree of bounding spheres built once per simulator, then
// each triangle's sphere and plane, cull the triangles that cannot beat the best so far.
// Exact up to rounding; depth-first, nearer child first, so the order (and the result) is the
// same on every call and every thread.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include "segment_math.hpp"
#include "ugrasp/shape/triangle_mesh.hpp"

namespace ugrasp::grasp::detail {

/// Distance from p to the triangle a, b, c (Ericson, Real-Time Collision Detection §5.1.5: the
/// Voronoi region of p by the barycentric signs).
inline double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return ap.norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return (ap - (d1 / (d1 - d3)) * ab).norm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return (ap - (d2 / (d2 - d6)) * ac).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return (bp - ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b)).norm();
  const double denom = 1.0 / (va + vb + vc);
  return (ap - (vb * denom) * ab - (vc * denom) * ac).norm();
}

/// Whether the segment p-q meets the triangle a, b, c (signed volumes: the segment's ends on
/// opposite sides of the plane, or on it, and the line through the triangle's inside).
inline bool segment_meets_triangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b,
                                   const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  const double sp = n.dot(p - a), sq = n.dot(q - a);
  if ((sp > 0.0 && sq > 0.0) || (sp < 0.0 && sq < 0.0)) return false;
  if (sp == 0.0 && sq == 0.0) return false;  // in the plane: the edge distances decide
  const Vec3 d = q - p;
  const double u = d.dot((b - p).cross(c - p)), v = d.dot((c - p).cross(a - p)),
               w = d.dot((a - p).cross(b - p));
  return (u >= 0.0 && v >= 0.0 && w >= 0.0) || (u <= 0.0 && v <= 0.0 && w <= 0.0);
}

/// Distance between the segment p-q and the triangle a, b, c (0 when they meet).
inline double segment_triangle_distance(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b,
                                        const Vec3& c) {
  if (segment_meets_triangle(p, q, a, b, c)) return 0.0;
  return std::min({point_triangle_distance(p, a, b, c), point_triangle_distance(q, a, b, c),
                   segment_segment_distance(p, q, a, b), segment_segment_distance(p, q, b, c),
                   segment_segment_distance(p, q, c, a)});
}

/// Squared distance from point p to segment a-b.
inline double point_segment_squared_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).squaredNorm();
}

/// A mesh's triangles in a tree of bounding spheres, for exact segment–surface distances.
class SegmentMeshDistance {
 public:
  SegmentMeshDistance() = default;
  explicit SegmentMeshDistance(const TriangleMesh& mesh) {
    const auto& v = mesh.vertices();
    for (const auto& t : mesh.triangles()) corners_.push_back({v[t[0]], v[t[1]], v[t[2]]});
    std::vector<std::int32_t> order(corners_.size());
    std::iota(order.begin(), order.end(), 0);
    if (order.empty()) return;
    build(order, 0, order.size());
    // Each leaf's triangles are order[first, first + count): store them in that order.
    std::vector<std::array<Vec3, 3>> sorted;
    for (const std::int32_t t : order) sorted.push_back(corners_[t]);
    corners_ = std::move(sorted);
    for (const auto& c : corners_) {
      Bound tb;
      tb.centre = (c[0] + c[1] + c[2]) / 3.0;
      for (const Vec3& p : c) tb.radius = std::max(tb.radius, (p - tb.centre).norm());
      tb.normal = (c[1] - c[0]).cross(c[2] - c[0]).normalized();
      tb.offset = tb.normal.dot(c[0]);
      bounds_.push_back(tb);
    }
  }

  bool empty() const { return nodes_.empty(); }

  /// Distance from the segment a-b (mesh frame) to the surface: exact, 0 when it meets a
  /// triangle. Only distances below `cutoff` are wanted: at or above it the answer is +inf
  /// (the search prunes everything that cannot come below; what it returns below the cutoff is
  /// the same value as without one).
  double distance(const Vec3& a, const Vec3& b,
                  double cutoff = std::numeric_limits<double>::infinity()) const {
    double best = cutoff;
    if (!nodes_.empty()) visit(0, a, b, best);
    return best < cutoff ? best : std::numeric_limits<double>::infinity();
  }

 private:
  static constexpr std::size_t kLeafSize = 4;
  struct Node {
    Vec3 centre = Vec3::Zero();
    double radius = 0.0;
    // A leaf holds triangles [first, first + count) of corners_; an inner node has children.
    std::int32_t first = 0, count = 0;
    std::int32_t left = -1, right = -1;
  };

  // Splits the triangles at the median of their centroids along the bounding box's longest
  // side (ties by index: the tree depends on the mesh alone).
  std::int32_t build(std::vector<std::int32_t>& order, std::size_t lo, std::size_t hi) {
    Eigen::AlignedBox3d box;
    for (std::size_t i = lo; i < hi; ++i)
      for (const Vec3& p : corners_[order[i]]) box.extend(p);
    Node node;
    node.centre = box.center();
    for (std::size_t i = lo; i < hi; ++i)
      for (const Vec3& p : corners_[order[i]])
        node.radius = std::max(node.radius, (p - node.centre).norm());
    const auto index = static_cast<std::int32_t>(nodes_.size());
    nodes_.push_back(node);
    if (hi - lo <= kLeafSize) {
      nodes_[index].first = static_cast<std::int32_t>(lo);
      nodes_[index].count = static_cast<std::int32_t>(hi - lo);
      return index;
    }
    int axis = 0;
    box.sizes().maxCoeff(&axis);
    const std::size_t mid = lo + (hi - lo) / 2;
    const auto centroid = [&](std::int32_t t) {
      return corners_[t][0][axis] + corners_[t][1][axis] + corners_[t][2][axis];
    };
    std::nth_element(order.begin() + std::ptrdiff_t(lo), order.begin() + std::ptrdiff_t(mid),
                     order.begin() + std::ptrdiff_t(hi), [&](std::int32_t x, std::int32_t y) {
                       const double cx = centroid(x), cy = centroid(y);
                       return cx < cy || (cx == cy && x < y);
                     });
    const std::int32_t left = build(order, lo, mid);
    const std::int32_t right = build(order, mid, hi);
    nodes_[index].left = left;
    nodes_[index].right = right;
    return index;
  }

  double lower_bound(const Node& n, const Vec3& a, const Vec3& b) const {
    return point_segment_distance(n.centre, a, b) - n.radius;
  }

  void visit(std::int32_t i, const Vec3& a, const Vec3& b, double& best) const {
    const Node& n = nodes_[i];
    if (n.left < 0) {
      for (std::int32_t t = n.first; t < n.first + n.count; ++t) {
        // Cheap lower bounds first: the triangle's bounding sphere, then its plane (a segment
        // with both ends on one side is at least the nearer end's height away).
        const Bound& tb = bounds_[t];
        const double reach = best + tb.radius;  // squared, to spare the square root
        if (point_segment_squared_distance(tb.centre, a, b) >= reach * reach) continue;
        const double ha = tb.normal.dot(a) - tb.offset, hb = tb.normal.dot(b) - tb.offset;
        if ((ha > 0.0) == (hb > 0.0) && std::min(std::abs(ha), std::abs(hb)) >= best) continue;
        const auto& c = corners_[t];
        best = std::min(best, segment_triangle_distance(a, b, c[0], c[1], c[2]));
      }
      return;
    }
    double dl = lower_bound(nodes_[n.left], a, b), dr = lower_bound(nodes_[n.right], a, b);
    std::int32_t first = n.left, second = n.right;
    if (dr < dl) {
      std::swap(first, second);
      std::swap(dl, dr);
    }
    if (dl < best) visit(first, a, b, best);
    if (dr < best) visit(second, a, b, best);
  }

  // Per triangle: its bounding sphere about the centroid and its plane n . x = offset.
  struct Bound {
    Vec3 centre = Vec3::Zero();
    double radius = 0.0;
    Vec3 normal = Vec3::UnitZ();
    double offset = 0.0;
  };
  std::vector<Bound> bounds_;
  std::vector<std::array<Vec3, 3>> corners_;  // per triangle, in leaf order after the build
  std::vector<Node> nodes_;
};

}  // namespace ugrasp::grasp::detail
