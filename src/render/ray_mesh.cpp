// Ray-mesh intersection for the renderer (src/render/ray_mesh.hpp).
#include "ray_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ugrasp::render::detail {
namespace {

// Entry distance of the ray into the box within (t_min, t_max), or +inf (slab test).
double box_entry(const Eigen::AlignedBox3d& b, const Vec3& o, const Vec3& inv_d, double t_min,
                 double t_max) {
  double lo = t_min, hi = t_max;
  for (int i = 0; i < 3; ++i) {
    double t0 = (b.min()[i] - o[i]) * inv_d[i], t1 = (b.max()[i] - o[i]) * inv_d[i];
    if (t0 > t1) std::swap(t0, t1);
    if (std::isnan(t0) || std::isnan(t1)) continue;  // d_i = 0 with o on the slab's face
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
    if (lo > hi) return std::numeric_limits<double>::infinity();
  }
  return lo;
}

}  // namespace

RayMesh::RayMesh(const TriangleMesh& mesh) {
  const auto& v = mesh.vertices();
  const auto& tris = mesh.triangles();
  const auto& normals = mesh.face_normals();
  const std::size_t n = tris.size();
  a_.resize(n), ab_.resize(n), ac_.resize(n), n_.resize(n), centroid_.resize(n);
  order_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 &a = v[static_cast<std::size_t>(tris[i][0])],
               &b = v[static_cast<std::size_t>(tris[i][1])],
               &c = v[static_cast<std::size_t>(tris[i][2])];
    a_[i] = a, ab_[i] = b - a, ac_[i] = c - a, n_[i] = normals[i];
    centroid_[i] = (a + b + c) / 3.0;
    order_[i] = static_cast<std::int32_t>(i);
  }
  nodes_.reserve(2 * n + 1);
  build(0, static_cast<std::int32_t>(n));
}

std::int32_t RayMesh::build(std::int32_t first, std::int32_t count) {
  const auto id = static_cast<std::int32_t>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d box, cbox;
  for (std::int32_t k = first; k < first + count; ++k) {
    const auto t = static_cast<std::size_t>(order_[static_cast<std::size_t>(k)]);
    box.extend(a_[t]).extend(a_[t] + ab_[t]).extend(a_[t] + ac_[t]);
    cbox.extend(centroid_[t]);
  }
  nodes_[static_cast<std::size_t>(id)].box = box;
  if (count <= 4) {
    nodes_[static_cast<std::size_t>(id)].first = first;
    nodes_[static_cast<std::size_t>(id)].count = count;
    return id;
  }
  int axis = 0;
  const Vec3 ext = cbox.sizes();
  for (int i = 1; i < 3; ++i)
    if (ext[i] > ext[axis]) axis = i;
  const auto begin = order_.begin() + first, mid = begin + count / 2, end = begin + count;
  std::nth_element(begin, mid, end, [&](std::int32_t x, std::int32_t y) {
    const double cx = centroid_[static_cast<std::size_t>(x)][axis],
                 cy = centroid_[static_cast<std::size_t>(y)][axis];
    return cx != cy ? cx < cy : x < y;  // a strict total order: the same tree on every run
  });
  const std::int32_t half = count / 2;
  const std::int32_t l = build(first, half);
  const std::int32_t r = build(first + half, count - half);
  nodes_[static_cast<std::size_t>(id)].left = l;
  nodes_[static_cast<std::size_t>(id)].right = r;
  return id;
}

bool RayMesh::intersect(const Vec3& o, const Vec3& d, double t_min, double t_max, double& t,
                        Vec3& normal) const {
  if (nodes_.empty()) return false;
  const Vec3 inv_d = d.cwiseInverse();
  double best = t_max;
  std::int32_t hit = -1;
  std::int32_t stack[64];
  int top = 0;
  if (box_entry(nodes_[0].box, o, inv_d, t_min, best) < best) stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
    if (box_entry(node.box, o, inv_d, t_min, best) >= best) continue;
    if (node.left < 0) {
      for (std::int32_t k = node.first; k < node.first + node.count; ++k) {
        const auto i = static_cast<std::size_t>(order_[static_cast<std::size_t>(k)]);
        const Vec3 p = d.cross(ac_[i]);
        const double det = ab_[i].dot(p);
        if (std::abs(det) < 1e-300) continue;  // parallel to the plane
        const double inv = 1.0 / det;
        const Vec3 s = o - a_[i];
        const double u = s.dot(p) * inv;
        if (u < 0.0 || u > 1.0) continue;
        const Vec3 q = s.cross(ab_[i]);
        const double v = d.dot(q) * inv;
        if (v < 0.0 || u + v > 1.0) continue;
        const double tt = ac_[i].dot(q) * inv;
        if (tt > t_min && tt < best) best = tt, hit = static_cast<std::int32_t>(i);
      }
      continue;
    }
    const Node& l = nodes_[static_cast<std::size_t>(node.left)];
    const Node& r = nodes_[static_cast<std::size_t>(node.right)];
    const double tl = box_entry(l.box, o, inv_d, t_min, best);
    const double tr = box_entry(r.box, o, inv_d, t_min, best);
    // Push the farther child first, so the nearer one is searched first.
    if (tl <= tr) {
      if (tr < best) stack[top++] = node.right;
      if (tl < best) stack[top++] = node.left;
    } else {
      if (tl < best) stack[top++] = node.left;
      if (tr < best) stack[top++] = node.right;
    }
  }
  if (hit < 0) return false;
  t = best;
  normal = n_[static_cast<std::size_t>(hit)];
  return true;
}

}  // namespace ugrasp::render::detail
