// Dense, regular samples of the primitives' surfaces for brute-force checks, with the largest
// distance from any surface point to its nearest sample (so a test knows how far the brute-force
// minimum may lie above the exact one).
#pragma once

#include <vector>

#include "ugrasp/shape/box.hpp"
#include "ugrasp/shape/cylinder.hpp"
#include "ugrasp/shape/sphere.hpp"

namespace ugrasp::test {

struct SurfaceGrid {
  std::vector<SurfacePoint> points;
  double covering_radius = 0.0;  // every surface point lies within this of some sample
};

/// n x n cell-centred grid per face, plus the face boundaries (so edges and corners are sampled).
inline SurfaceGrid box_grid(const Box& b, int n) {
  SurfaceGrid g;
  const Vec3 h = b.half_extents();
  double max_cell = 0.0;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (double s : {1.0, -1.0}) {
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; j <= n; ++j) {
          SurfacePoint p;
          p.point[axis] = s * h[axis];
          p.point[u] = -h[u] + 2.0 * h[u] * i / n;
          p.point[v] = -h[v] + 2.0 * h[v] * j / n;
          p.normal = Vec3::Zero();
          p.normal[axis] = s;
          g.points.push_back(p);
        }
      }
      max_cell = std::max(max_cell, std::hypot(2.0 * h[u] / n, 2.0 * h[v] / n));
    }
  }
  g.covering_radius = 0.5 * max_cell;
  return g;
}

/// Side: n_phi x n_z vertices; caps: rings every r / n_r with n_phi points each.
inline SurfaceGrid cylinder_grid(const Cylinder& c, int n_phi, int n_z, int n_r) {
  SurfaceGrid g;
  const double r = c.radius(), h = 0.5 * c.height();
  for (int i = 0; i < n_phi; ++i) {
    const double phi = 2.0 * kPi * i / n_phi;
    const Vec3 d(std::cos(phi), std::sin(phi), 0.0);
    for (int j = 0; j <= n_z; ++j)
      g.points.push_back({Vec3(r * d.x(), r * d.y(), -h + 2.0 * h * j / n_z), d, true});
    for (int k = 0; k <= n_r; ++k) {
      const double rad = r * k / n_r;
      for (double s : {1.0, -1.0})
        g.points.push_back({Vec3(rad * d.x(), rad * d.y(), s * h), Vec3(0, 0, s), true});
    }
  }
  const double arc = 2.0 * kPi * r / n_phi;
  g.covering_radius = 0.5 * std::max(std::hypot(arc, 2.0 * h / n_z), std::hypot(arc, r / n_r));
  return g;
}

/// Latitude-longitude grid: n_theta bands from pole to pole, n_phi meridians.
inline SurfaceGrid sphere_grid(const Sphere& s, int n_theta, int n_phi) {
  SurfaceGrid g;
  const double r = s.radius();
  for (int i = 0; i <= n_theta; ++i) {
    const double theta = kPi * i / n_theta;
    for (int j = 0; j < n_phi; ++j) {
      const double phi = 2.0 * kPi * j / n_phi;
      const Vec3 d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                   std::cos(theta));
      g.points.push_back({r * d, d, true});
    }
  }
  // A cell is at most r dtheta by r dphi (at the equator); its points are within half the
  // diagonal of a corner (chords are shorter than arcs).
  g.covering_radius = 0.5 * r * std::hypot(kPi / n_theta, 2.0 * kPi / n_phi);
  return g;
}

}  // namespace ugrasp::test
