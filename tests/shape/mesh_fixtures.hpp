// Meshes for the shape tests and benchmarks, and an independent brute-force reference for the
// mesh queries (a different algorithm from the BVH's region test: project on the plane, test the
// projection against the edges, otherwise take the nearest of the three segments).
#pragma once

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "ugrasp/shape/triangle_mesh.hpp"

namespace ugrasp::test {

inline const std::string kAssimpModels = "/usr/share/assimp/models";
inline const std::string kOpenCvBunny = "/usr/share/doc/opencv-doc/examples/viz/data/bunny.ply";

/// A closed, star-shaped, bumpy "UV sphere" of radius ~r: `slices` around z, `stacks` bands
/// (2 * slices * (stacks - 1) triangles). bump = 0 gives a convex polyhedron.
inline TriangleMesh blob(int slices, int stacks, double r, double bump, std::string name = "") {
  std::vector<Vec3> v;
  std::vector<TriangleMesh::Triangle> t;
  auto radius = [&](double theta, double phi) {
    return r * (1.0 + bump * std::sin(3 * phi) * std::sin(2 * theta) +
                0.5 * bump * std::cos(5 * theta));
  };
  v.push_back(Vec3(0, 0, radius(0, 0)));  // north pole
  for (int i = 1; i < stacks; ++i) {
    const double theta = kPi * i / stacks;
    for (int j = 0; j < slices; ++j) {
      const double phi = 2 * kPi * j / slices;
      const double rr = radius(theta, phi);
      v.push_back(rr * Vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                            std::cos(theta)));
    }
  }
  v.push_back(Vec3(0, 0, -radius(kPi, 0)));  // south pole
  const int south = static_cast<int>(v.size()) - 1;
  auto ring = [&](int i, int j) { return 1 + (i - 1) * slices + (j % slices); };
  for (int j = 0; j < slices; ++j) t.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i + 1 < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      t.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      t.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  for (int j = 0; j < slices; ++j)
    t.push_back({south, ring(stacks - 1, j + 1), ring(stacks - 1, j)});
  return TriangleMesh(std::move(v), std::move(t), std::move(name));
}

/// Icosahedron subdivided `levels` times and projected on the sphere of radius r
/// (20 * 4^levels triangles, closed, convex).
inline TriangleMesh icosphere(int levels, double r) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v{{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                      {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  std::vector<TriangleMesh::Triangle> t{
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (Vec3& p : v) p.normalize();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<TriangleMesh::Triangle> next;
    for (const auto& f : t) {
      const int ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
      next.push_back({f[0], ab, ca});
      next.push_back({f[1], bc, ab});
      next.push_back({f[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    t = std::move(next);
  }
  for (Vec3& p : v) p *= r;
  return TriangleMesh(std::move(v), std::move(t));
}

/// Reference closest point on triangle abc (an algorithm independent of the BVH's).
inline Vec3 reference_closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                          const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  const Vec3 proj = p - (n.dot(p - a) / n.squaredNorm()) * n;
  if ((b - a).cross(proj - a).dot(n) >= 0 && (c - b).cross(proj - b).dot(n) >= 0 &&
      (a - c).cross(proj - c).dot(n) >= 0)
    return proj;
  auto seg = [&](const Vec3& s, const Vec3& e) {
    const double u = std::clamp((p - s).dot(e - s) / (e - s).squaredNorm(), 0.0, 1.0);
    return Vec3(s + u * (e - s));
  };
  Vec3 best = seg(a, b);
  for (const Vec3& x : {seg(b, c), seg(c, a)})
    if ((x - p).squaredNorm() < (best - p).squaredNorm()) best = x;
  return best;
}

struct BruteResult {
  double distance = INFINITY;
  int triangle = -1;
};

/// Brute force over every triangle, or over those with n . (v - a) > 0 when `viewpoint` is given.
inline BruteResult brute_force(const TriangleMesh& m, const Vec3& q, const Vec3* viewpoint) {
  BruteResult r;
  const auto& v = m.vertices();
  const auto& n = m.face_normals();
  for (std::size_t i = 0; i < m.num_triangles(); ++i) {
    const auto& t = m.triangles()[i];
    if (viewpoint && !(n[i].dot(*viewpoint - v[t[0]]) > 0.0)) continue;
    const double d = (reference_closest_on_triangle(q, v[t[0]], v[t[1]], v[t[2]]) - q).norm();
    if (d < r.distance) r.distance = d, r.triangle = static_cast<int>(i);
  }
  return r;
}

}  // namespace ugrasp::test
