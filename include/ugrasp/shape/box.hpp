// Box centred on its frame origin, edges along the frame axes, full side lengths (sx, sy, sz)
// (docs/design.md "Object frames"; the same convention as fcl::Box).
//
// Header-only and allocation-free in the queries. Immutable once built: const queries are
// thread-safe.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "ugrasp/shape/shape.hpp"

namespace ugrasp {

namespace detail {

/// Throws std::invalid_argument naming `field` unless `value` is positive and finite.
inline void require_positive_dimension(const char* shape, const char* field, double value) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string(shape) + " " + field +
                                " must be positive and finite (got " + std::to_string(value) + ")");
}

/// The rotation group of an axis-aligned box with half extents h: the proper signed permutation
/// matrices that map |h| onto itself (4 elements for distinct sides, 8 with two equal sides, 24
/// for a cube). Identity first, then Rx(pi), Ry(pi), Rz(pi), then the rest in a fixed order.
/// Sides are "equal" when they differ by at most 1e-9 relative.
inline std::vector<Quat> box_rotation_group(const Vec3& h) {
  std::vector<Quat> group{Quat::Identity(), Quat(0, 1, 0, 0), Quat(0, 0, 1, 0), Quat(0, 0, 0, 1)};
  auto same = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(a, b); };
  const std::array<std::array<int, 3>, 6> perms{
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (const auto& p : perms) {
    if (p == std::array<int, 3>{0, 1, 2}) continue;  // the four above
    // Row i of the matrix picks axis p[i]: it maps h[p[i]] onto axis i.
    if (!(same(h[p[0]], h[0]) && same(h[p[1]], h[1]) && same(h[p[2]], h[2]))) continue;
    for (int signs = 0; signs < 8; ++signs) {
      Mat3 m = Mat3::Zero();
      for (int i = 0; i < 3; ++i) m(i, p[i]) = (signs >> i) & 1 ? -1.0 : 1.0;
      if (m.determinant() < 0) continue;
      group.emplace_back(m);
    }
  }
  return group;
}

}  // namespace detail

class Box {
 public:
  /// Full side lengths in metres. Throws std::invalid_argument naming the side (sx, sy or sz)
  /// when one is not positive and finite.
  Box(double sx, double sy, double sz) : h_(0.5 * sx, 0.5 * sy, 0.5 * sz) {
    detail::require_positive_dimension("box", "side sx", sx);
    detail::require_positive_dimension("box", "side sy", sy);
    detail::require_positive_dimension("box", "side sz", sz);
    sym_.rotations = detail::box_rotation_group(h_);
    const double ax = sy * sz, ay = sx * sz, az = sx * sy;  // face areas (two faces each)
    area_ = 2.0 * (ax + ay + az);
    face_cdf_ = {ax, 2 * ax, 2 * ax + ay, 2 * (ax + ay), 2 * (ax + ay) + az};
  }
  explicit Box(const Vec3& sides) : Box(sides.x(), sides.y(), sides.z()) {}

  Vec3 sides() const { return 2.0 * h_; }
  const Vec3& half_extents() const { return h_; }

  /// Closest surface point. Outside, it is the clamp of q to the box; inside, the projection on
  /// the nearest face. The normal is that of the face whose plane q is farthest beyond (or
  /// nearest to, inside): on an edge or corner that is the face with the largest excess.
  SurfacePoint closest(const Vec3& q) const {
    int axis = 0;
    double best = std::abs(q.x()) - h_.x();
    for (int i = 1; i < 3; ++i) {
      const double e = std::abs(q[i]) - h_[i];
      if (e > best) best = e, axis = i;
    }
    SurfacePoint out;
    out.point = q.cwiseMax(-h_).cwiseMin(h_);
    const double s = q[axis] < 0.0 ? -1.0 : 1.0;
    out.point[axis] = s * h_[axis];
    out.normal = Vec3::Zero();
    out.normal[axis] = s;
    return out;
  }

  /// Closest point over the faces facing the viewpoint. Face +i is visible iff v_i > h_i
  /// (n . (v - x) = v_i - h_i on that face), so at most three faces are; the closest point on a
  /// face is q clamped to the face rectangle. found = false when the viewpoint is inside.
  SurfacePoint closest_visible(const Vec3& q, const Vec3& viewpoint) const {
    const Vec3 c = q.cwiseMax(-h_).cwiseMin(h_);
    const Vec3 dc = q - c;
    const double total = dc.squaredNorm();
    double best = std::numeric_limits<double>::infinity();
    int axis = -1;
    double sign = 1.0;
    for (int i = 0; i < 3; ++i) {
      double s;
      if (viewpoint[i] > h_[i]) {
        s = 1.0;
      } else if (viewpoint[i] < -h_[i]) {
        s = -1.0;
      } else {
        continue;
      }
      const double di = q[i] - s * h_[i];
      const double d2 = total - dc[i] * dc[i] + di * di;
      if (d2 < best) best = d2, axis = i, sign = s;
    }
    SurfacePoint out;
    if (axis < 0) {
      out.found = false;
      return out;
    }
    out.point = c;
    out.point[axis] = sign * h_[axis];
    out.normal = Vec3::Zero();
    out.normal[axis] = sign;
    return out;
  }

  /// Uniform by area: a face with probability proportional to its area, then a uniform point.
  SurfacePoint sample_surface(Rng& rng) const {
    const double u = rng.uniform() * area_;
    int face = 0;
    while (face < 5 && u >= face_cdf_[face]) ++face;
    const int axis = face / 2;
    const double s = face % 2 == 0 ? 1.0 : -1.0;
    SurfacePoint out;
    for (int i = 0; i < 3; ++i) out.point[i] = rng.uniform(-h_[i], h_[i]);
    out.point[axis] = s * h_[axis];
    out.normal = Vec3::Zero();
    out.normal[axis] = s;
    return out;
  }

  double area() const { return area_; }
  double volume() const { return 8.0 * h_.prod(); }
  double bounding_radius() const { return h_.norm(); }
  Eigen::AlignedBox3d bounding_box() const { return Eigen::AlignedBox3d(-h_, h_); }
  /// {I, Rx(pi), Ry(pi), Rz(pi)}, plus the axis permutations allowed by equal sides.
  const Symmetry& symmetry() const { return sym_; }

 private:
  Vec3 h_;  // half extents
  double area_ = 0.0;
  std::array<double, 5> face_cdf_{};  // cumulative areas of faces +x, -x, +y, -y, +z
  Symmetry sym_;
};

}  // namespace ugrasp
