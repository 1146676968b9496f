// Solid cylinder centred on its frame origin, axis z, radius r, height H (from z = -H/2 to
// z = +H/2; docs/design.md "Object frames"; the same convention as fcl::Cylinder). Its surface is
// the side plus two caps.
//
// Header-only and allocation-free in the queries. Immutable once built: const queries are
// thread-safe.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "ugrasp/shape/box.hpp"  // detail::require_positive_dimension
#include "ugrasp/shape/shape.hpp"

namespace ugrasp {

class Cylinder {
 public:
  /// Throws std::invalid_argument naming the field (radius or height) when it is not positive
  /// and finite.
  Cylinder(double radius, double height) : r_(radius), h_(0.5 * height) {
    detail::require_positive_dimension("cylinder", "radius", radius);
    detail::require_positive_dimension("cylinder", "height", height);
    sym_.axis = Vec3::UnitZ();
    sym_.rotations = {Quat::Identity(), Quat(0, 1, 0, 0)};  // I, Rx(pi): swaps the caps
    side_area_ = 2.0 * kPi * r_ * height;
    cap_area_ = kPi * r_ * r_;
  }

  double radius() const { return r_; }
  double height() const { return 2.0 * h_; }

  /// Closest surface point. Outside, q is clamped to the solid (radially and in z); inside, it is
  /// projected on the nearer of the side and the nearer cap. The normal is the side's (radial)
  /// or the cap's (+-z), whichever surface q is farther beyond (nearer to, inside); on the rim
  /// that is the one with the larger excess. On the axis the radial direction is +x.
  SurfacePoint closest(const Vec3& q) const {
    const double rho = std::hypot(q.x(), q.y());
    const double ex_side = rho - r_, ex_cap = std::abs(q.z()) - h_;
    const double dx = rho > 1e-300 ? q.x() / rho : 1.0, dy = rho > 1e-300 ? q.y() / rho : 0.0;
    const double zs = q.z() < 0.0 ? -1.0 : 1.0;
    SurfacePoint out;
    if (ex_side >= ex_cap) {  // side normal
      out.point = {r_ * dx, r_ * dy, std::clamp(q.z(), -h_, h_)};
      out.normal = {dx, dy, 0.0};
    } else {  // cap normal
      const double s = rho > r_ ? r_ / rho : 1.0;
      out.point = {q.x() * s, q.y() * s, zs * h_};
      out.normal = {0.0, 0.0, zs};
    }
    return out;
  }

  /// Closest point among the visible cap (the top one iff v_z > H/2, the bottom one iff
  /// v_z < -H/2) and the visible part of the side. A side point with radial direction d is
  /// visible iff d . v_xy > r, i.e. within the arc of half-angle acos(r / |v_xy|) about v_xy's
  /// direction; since |q - x|^2 separates into a radial and an axial term, the closest side point
  /// has z = clamp(q_z) and d = q_xy's direction clamped (in angle) to that arc. Exact; the
  /// boundary of the visible set (where n . (v - x) = 0) counts as visible, as for the sphere.
  /// found = false when the viewpoint is inside the cylinder.
  SurfacePoint closest_visible(const Vec3& q, const Vec3& viewpoint) const {
    SurfacePoint out;
    double best = std::numeric_limits<double>::infinity();
    // Side.
    const double vr2 = viewpoint.x() * viewpoint.x() + viewpoint.y() * viewpoint.y();
    if (vr2 > r_ * r_) {
      const double vr = std::sqrt(vr2);
      const double ux = viewpoint.x() / vr, uy = viewpoint.y() / vr;
      const double cos_a = r_ / vr, sin_a = std::sqrt(std::max(0.0, 1.0 - cos_a * cos_a));
      const double rho = std::hypot(q.x(), q.y());
      double dx = ux, dy = uy;
      if (rho > 1e-300) dx = q.x() / rho, dy = q.y() / rho;
      if (dx * ux + dy * uy < cos_a) {  // outside the arc: the nearer arc end
        const double s = ux * dy - uy * dx >= 0.0 ? 1.0 : -1.0;
        dx = cos_a * ux - s * sin_a * uy;
        dy = cos_a * uy + s * sin_a * ux;
      }
      const double z = std::clamp(q.z(), -h_, h_);
      const double ex = q.x() - r_ * dx, ey = q.y() - r_ * dy, ez = q.z() - z;
      best = ex * ex + ey * ey + ez * ez;
      out.point = {r_ * dx, r_ * dy, z};
      out.normal = {dx, dy, 0.0};
    }
    // The cap facing the viewpoint, if any.
    double zs = 0.0;
    if (viewpoint.z() > h_) {
      zs = 1.0;
    } else if (viewpoint.z() < -h_) {
      zs = -1.0;
    }
    if (zs != 0.0) {
      const double rho2 = q.x() * q.x() + q.y() * q.y();
      const double s = rho2 > r_ * r_ ? r_ / std::sqrt(rho2) : 1.0;
      const double ex = q.x() * (1.0 - s), ey = q.y() * (1.0 - s), ez = q.z() - zs * h_;
      const double d2 = ex * ex + ey * ey + ez * ez;
      if (d2 < best) {
        best = d2;
        out.point = {q.x() * s, q.y() * s, zs * h_};
        out.normal = {0.0, 0.0, zs};
      }
    }
    out.found = best < std::numeric_limits<double>::infinity();
    return out;
  }

  /// Uniform by area: side or a cap with probability proportional to its area.
  SurfacePoint sample_surface(Rng& rng) const {
    const double u = rng.uniform() * area();
    SurfacePoint out;
    if (u < side_area_) {
      const double phi = rng.uniform(0.0, 2.0 * kPi);
      const double c = std::cos(phi), s = std::sin(phi);
      out.point = {r_ * c, r_ * s, rng.uniform(-h_, h_)};
      out.normal = {c, s, 0.0};
    } else {
      const double zs = u < side_area_ + cap_area_ ? 1.0 : -1.0;
      const double rad = r_ * std::sqrt(rng.uniform());  // uniform on the disc
      const double phi = rng.uniform(0.0, 2.0 * kPi);
      out.point = {rad * std::cos(phi), rad * std::sin(phi), zs * h_};
      out.normal = {0.0, 0.0, zs};
    }
    return out;
  }

  double area() const { return side_area_ + 2.0 * cap_area_; }
  double volume() const { return cap_area_ * 2.0 * h_; }
  double bounding_radius() const { return std::hypot(r_, h_); }
  Eigen::AlignedBox3d bounding_box() const {
    return Eigen::AlignedBox3d(Vec3(-r_, -r_, -h_), Vec3(r_, r_, h_));
  }
  /// Continuous about z, and {I, Rx(pi)} (upside down).
  const Symmetry& symmetry() const { return sym_; }

 private:
  double r_, h_;  // radius, half height
  double side_area_ = 0.0, cap_area_ = 0.0;
  Symmetry sym_;
};

}  // namespace ugrasp
