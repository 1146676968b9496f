// The BVH behind TriangleMesh's queries (see mesh_bvh.hpp and docs/shapes.md).
#include "mesh_bvh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace ugrasp::detail {

namespace {

constexpr int kBins = 16;         // SAH bins per split
constexpr int kMedianDepth = 40;  // below this depth, split at the median: depth stays bounded
constexpr int kMaxStack = 128;    // > kMedianDepth + log2(2^31)

double half_area(const Eigen::AlignedBox3d& b) {
  if (b.isEmpty()) return 0.0;
  const Vec3 e = b.sizes();
  return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
}

inline double box_distance2(const BvhNode& n, const Vec3& q) {
  const Vec3 d = (n.lo - q).cwiseMax(q - n.hi).cwiseMax(0.0);
  return d.squaredNorm();
}

/// Offset from t.a of the point of triangle t closest to a + ap (Ericson 2005, 5.1.5, with the
/// dot products of bp = ap - ab and cp = ap - ac expanded through the precomputed edge products).
inline Vec3 closest_offset(const BvhTriangle& t, const Vec3& ap) {
  const double d1 = t.ab.dot(ap), d2 = t.ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return Vec3::Zero();  // vertex a
  const double d3 = d1 - t.ab2, d4 = d2 - t.ab_ac;
  if (d3 >= 0.0 && d4 <= d3) return t.ab;  // vertex b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return (d1 / (d1 - d3)) * t.ab;  // edge ab
  const double d5 = d1 - t.ab_ac, d6 = d2 - t.ac2;
  if (d6 >= 0.0 && d5 <= d6) return t.ac;  // vertex c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return (d2 / (d2 - d6)) * t.ac;  // edge ac
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {  // edge bc
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return t.ab + w * (t.ac - t.ab);
  }
  const double denom = 1.0 / (va + vb + vc);  // interior
  return (vb * denom) * t.ab + (vc * denom) * t.ac;
}

}  // namespace

struct BvhBuilder {
  Bvh& bvh;
  const std::vector<Vec3>& vertices;
  const std::vector<TriangleMesh::Triangle>& tris;
  const std::vector<Vec3>& normals;
  int leaf_size;
  std::vector<std::int32_t> order;
  std::vector<Vec3> centroids;
  std::vector<Eigen::AlignedBox3d> boxes;

  void run() {
    const int n = static_cast<int>(tris.size());
    order.resize(n);
    centroids.resize(n);
    boxes.resize(n);
    for (int i = 0; i < n; ++i) {
      order[i] = i;
      Eigen::AlignedBox3d b;
      for (int k = 0; k < 3; ++k) b.extend(vertices[tris[i][k]]);
      boxes[i] = b;
      centroids[i] = b.center();
    }
    bvh.nodes_.clear();
    bvh.nodes_.reserve(2 * n / std::max(1, leaf_size) + 2);
    bvh.depth_ = 0;
    build(0, n, 1);
    bvh.tris_.resize(n);
    for (int i = 0; i < n; ++i) {
      const auto& tri = tris[order[i]];
      BvhTriangle& t = bvh.tris_[i];
      t.a = vertices[tri[0]];
      t.ab = vertices[tri[1]] - t.a;
      t.ac = vertices[tri[2]] - t.a;
      t.n = normals[order[i]];
      t.ab2 = t.ab.squaredNorm();
      t.ab_ac = t.ab.dot(t.ac);
      t.ac2 = t.ac.squaredNorm();
      t.face = order[i];
    }
  }

  // Builds the subtree over order[begin, end) and returns its node index.
  int build(int begin, int end, int depth) {
    bvh.depth_ = std::max(bvh.depth_, depth);
    const int index = static_cast<int>(bvh.nodes_.size());
    bvh.nodes_.emplace_back();
    Eigen::AlignedBox3d box, cbox;
    for (int i = begin; i < end; ++i) {
      box.extend(boxes[order[i]]);
      cbox.extend(centroids[order[i]]);
    }
    const int count = end - begin;
    int mid = -1;
    if (count > leaf_size) mid = split(begin, end, cbox, depth);
    if (mid < 0) {
      BvhNode& node = bvh.nodes_[index];
      node.index = begin;
      node.count = count;
    } else {
      build(begin, mid, depth + 1);  // lands at index + 1
      const int right = build(mid, end, depth + 1);
      bvh.nodes_[index].index = right;
      bvh.nodes_[index].count = 0;
    }
    BvhNode& node = bvh.nodes_[index];
    node.lo = box.min();
    node.hi = box.max();
    set_cone(node, begin, end);
    return index;
  }

  // Partition point of order[begin, end), or -1 for a leaf.
  int split(int begin, int end, const Eigen::AlignedBox3d& cbox, int depth) {
    const Vec3 extent = cbox.sizes();
    int axis = 0;
    extent.maxCoeff(&axis);
    const int count = end - begin;
    auto median = [&] {
      const int mid = begin + count / 2;
      std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                       [&](std::int32_t a, std::int32_t b) {
                         return centroids[a][axis] < centroids[b][axis] ||
                                (centroids[a][axis] == centroids[b][axis] && a < b);
                       });
      return mid;
    };
    if (!(extent[axis] > 0.0) || depth >= kMedianDepth) return median();
    // Binned SAH: cost of a split = halfarea(L) * |L| + halfarea(R) * |R|.
    std::array<Eigen::AlignedBox3d, kBins> bin_box;
    std::array<int, kBins> bin_count{};
    const double lo = cbox.min()[axis], scale = kBins / extent[axis];
    auto bin_of = [&](std::int32_t t) {
      return std::min(kBins - 1, static_cast<int>((centroids[t][axis] - lo) * scale));
    };
    for (int i = begin; i < end; ++i) {
      const int b = bin_of(order[i]);
      bin_box[b].extend(boxes[order[i]]);
      ++bin_count[b];
    }
    std::array<double, kBins> right_cost{};
    Eigen::AlignedBox3d acc;
    int acc_count = 0;
    for (int b = kBins - 1; b > 0; --b) {
      acc.extend(bin_box[b]);
      acc_count += bin_count[b];
      right_cost[b] = half_area(acc) * acc_count;
    }
    acc.setEmpty();
    acc_count = 0;
    double best = std::numeric_limits<double>::infinity();
    int best_bin = -1;
    for (int b = 1; b < kBins; ++b) {  // split between bins b - 1 and b
      acc.extend(bin_box[b - 1]);
      acc_count += bin_count[b - 1];
      if (acc_count == 0 || acc_count == count) continue;
      const double cost = half_area(acc) * acc_count + right_cost[b];
      if (cost < best) best = cost, best_bin = b;
    }
    if (best_bin < 0) return median();
    const auto it = std::stable_partition(order.begin() + begin, order.begin() + end,
                                          [&](std::int32_t t) { return bin_of(t) < best_bin; });
    return static_cast<int>(it - order.begin());
  }

  void set_cone(BvhNode& node, int begin, int end) const {
    Vec3 sum = Vec3::Zero();
    for (int i = begin; i < end; ++i) sum += normals[order[i]];
    const double len = sum.norm();
    const Vec3 centre = 0.5 * (node.lo + node.hi);
    double slack = -std::numeric_limits<double>::infinity();
    for (int i = begin; i < end; ++i) {
      const int t = order[i];
      slack = std::max(slack, normals[t].dot(centre - vertices[tris[t][0]]));
    }
    node.plane_slack = slack;
    if (len < 1e-9 * (end - begin)) {  // normals cancel: no useful cone
      node.axis = Vec3::UnitZ();
      node.cos_half = -1.0;
      node.sin_half = 0.0;
      return;
    }
    node.axis = sum / len;
    double c = 1.0;
    for (int i = begin; i < end; ++i) c = std::min(c, normals[order[i]].dot(node.axis));
    // Widen slightly so rounding in the normals can never make the cone too narrow.
    c = std::max(-1.0, c - 1e-12);
    node.cos_half = c;
    node.sin_half = std::sqrt(std::max(0.0, 1.0 - c * c));
  }
};

void Bvh::build(const std::vector<Vec3>& vertices, const std::vector<TriangleMesh::Triangle>& tris,
                const std::vector<Vec3>& normals, int leaf_size) {
  BvhBuilder builder{*this, vertices, tris, normals, std::clamp(leaf_size, 1, 16), {}, {}, {}};
  builder.run();
}

// max over n in the cone of n . w is |w| cos(max(0, psi - theta)), psi = angle(axis, w); adding
// plane_slack >= n_t . (centre - a_t) bounds n_t . (v - a_t) from above for every triangle t.
bool Bvh::culled(const BvhNode& node, const Vec3& viewpoint) const {
  if (node.cos_half <= -1.0) return false;
  const Vec3 w = viewpoint - 0.5 * (node.lo + node.hi);
  const double wn = w.norm();
  double reach = wn;
  if (wn > 0.0) {
    const double cos_psi = node.axis.dot(w) / wn;
    if (cos_psi < node.cos_half) {
      const double sin_psi = std::sqrt(std::max(0.0, 1.0 - cos_psi * cos_psi));
      reach = wn * (cos_psi * node.cos_half + sin_psi * node.sin_half);
    }
  }
  // Margin for rounding, far above the error of either side's arithmetic.
  const double margin = 1e-12 * (wn + (node.hi - node.lo).norm());
  return reach + node.plane_slack < -margin;
}

MeshHit Bvh::closest(const Vec3& q) const {
  MeshHit hit;
  if (nodes_.empty()) {
    hit.surface.found = false;
    return hit;
  }
  double best2 = std::numeric_limits<double>::infinity();
  int best_tri = -1;
  Vec3 best_point = Vec3::Zero();
  struct Entry {
    int node;
    double d2;
  };
  Entry stack[kMaxStack];
  int sp = 0;
  int node = 0;
  for (;;) {
    const BvhNode& nd = nodes_[node];
    if (nd.count > 0) {
      for (int i = nd.index, e = nd.index + nd.count; i < e; ++i) {
        const BvhTriangle& t = tris_[i];
        const Vec3 ap = q - t.a;
        const double plane = t.n.dot(ap);
        if (plane * plane >= best2) continue;  // the plane is a lower bound
        const Vec3 off = closest_offset(t, ap);
        const double d2 = (ap - off).squaredNorm();
        if (d2 < best2) best2 = d2, best_tri = i, best_point = t.a + off;
      }
    } else {
      int l = node + 1, r = nd.index;
      double dl = box_distance2(nodes_[l], q), dr = box_distance2(nodes_[r], q);
      if (dr < dl) std::swap(l, r), std::swap(dl, dr);
      if (dl < best2) {
        if (dr < best2) stack[sp++] = {r, dr};
        node = l;
        continue;
      }
    }
    for (;;) {
      if (sp == 0) {
        hit.surface.point = best_point;
        hit.surface.normal = tris_[best_tri].n;
        hit.triangle = tris_[best_tri].face;
        return hit;
      }
      --sp;
      if (stack[sp].d2 < best2) break;
    }
    node = stack[sp].node;
  }
}

MeshHit Bvh::closest_visible(const Vec3& q, const Vec3& viewpoint) const {
  MeshHit hit;
  hit.surface.found = false;
  if (nodes_.empty() || culled(nodes_[0], viewpoint)) return hit;
  double best2 = std::numeric_limits<double>::infinity();
  int best_tri = -1;
  Vec3 best_point = Vec3::Zero();
  struct Entry {
    int node;
    double d2;
  };
  Entry stack[kMaxStack];
  int sp = 0;
  int node = 0;
  for (;;) {
    const BvhNode& nd = nodes_[node];
    if (nd.count > 0) {
      for (int i = nd.index, e = nd.index + nd.count; i < e; ++i) {
        const BvhTriangle& t = tris_[i];
        if (!(t.n.dot(viewpoint - t.a) > 0.0)) continue;  // back-facing (DESIGN "Visibility")
        const Vec3 ap = q - t.a;
        const double plane = t.n.dot(ap);
        if (plane * plane >= best2) continue;
        const Vec3 off = closest_offset(t, ap);
        const double d2 = (ap - off).squaredNorm();
        if (d2 < best2) best2 = d2, best_tri = i, best_point = t.a + off;
      }
    } else {
      int l = node + 1, r = nd.index;
      double dl = box_distance2(nodes_[l], q), dr = box_distance2(nodes_[r], q);
      if (dl < best2 && culled(nodes_[l], viewpoint)) dl = std::numeric_limits<double>::infinity();
      if (dr < best2 && culled(nodes_[r], viewpoint)) dr = std::numeric_limits<double>::infinity();
      if (dr < dl) std::swap(l, r), std::swap(dl, dr);
      if (dl < best2) {
        if (dr < best2) stack[sp++] = {r, dr};
        node = l;
        continue;
      }
    }
    for (;;) {
      if (sp == 0) {
        if (best_tri >= 0) {
          hit.surface = {best_point, tris_[best_tri].n, true};
          hit.triangle = tris_[best_tri].face;
        }
        return hit;
      }
      --sp;
      if (stack[sp].d2 < best2) break;
    }
    node = stack[sp].node;
  }
}

}  // namespace ugrasp::detail
