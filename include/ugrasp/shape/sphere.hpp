// Sphere of radius r centred on its frame origin.
#pragma once

#include <cmath>
#include <stdexcept>

#include "ugrasp/shape/shape.hpp"

namespace ugrasp {

class Sphere {
 public:
  explicit Sphere(double radius) : r_(radius) {
    if (!(radius > 0.0) || !std::isfinite(radius))
      throw std::invalid_argument("sphere radius must be positive and finite");
    sym_.isotropic = true;
  }

  double radius() const { return r_; }

  SurfacePoint closest(const Vec3& q) const {
    const double n = q.norm();
    const Vec3 dir = n > 1e-15 ? Vec3(q / n) : Vec3::UnitZ();
    return {r_ * dir, dir, true};
  }

  /// The visible cap is {x : x.v > r^2} for viewpoint v outside the sphere. The closest visible
  /// point is the radial projection when it lies on the cap, otherwise the nearest point of the
  /// cap's boundary circle (the cap is geodesically convex, so its closest point to q is the
  /// radial projection clamped to the cap in angle).
  SurfacePoint closest_visible(const Vec3& q, const Vec3& viewpoint) const {
    const double vn = viewpoint.norm();
    if (vn <= r_) return {Vec3::Zero(), Vec3::UnitZ(), false};
    const Vec3 c = viewpoint / vn;   // cap centre direction
    const double cos_cap = r_ / vn;  // boundary: x.c = r cos_cap
    const double qn = q.norm();
    Vec3 d = qn > 1e-15 ? Vec3(q / qn) : c;
    if (d.dot(c) > cos_cap) return {r_ * d, d, true};
    // Rotate toward the cap centre within the plane (c, d) until on the boundary circle.
    Vec3 perp = d - d.dot(c) * c;
    const double pn = perp.norm();
    if (pn < 1e-15) {  // q diametrically opposite: every boundary point is equally close
      perp = c.unitOrthogonal();
    } else {
      perp /= pn;
    }
    const double sin_cap = std::sqrt(std::max(0.0, 1.0 - cos_cap * cos_cap));
    d = cos_cap * c + sin_cap * perp;
    return {r_ * d, d, true};
  }

  SurfacePoint sample_surface(Rng& rng) const {
    const Vec3 d = rng.unit_vector();
    return {r_ * d, d, true};
  }

  double area() const { return 4.0 * kPi * r_ * r_; }
  double bounding_radius() const { return r_; }
  Eigen::AlignedBox3d bounding_box() const {
    return Eigen::AlignedBox3d(Vec3::Constant(-r_), Vec3::Constant(r_));
  }
  const Symmetry& symmetry() const { return sym_; }

 private:
  double r_;
  Symmetry sym_;
};

}  // namespace ugrasp
