// SE(3) δ-balls for the Scaling Series (Petrovskaya & Khatib 2011; docs/design.md "Algorithms"):
// one metric for translation and rotation, uniform sampling inside a ball, and fast membership
// tests.
//
// A ball of radius (δ_t, δ_r) about pose (R, t) is the product
//   { (R', t') : ‖t' − t‖ ≤ δ_t  and  dist(R, R') ≤ δ_r }.
// The Scaling Series shrinks both radii by the same zoom factor, so δ_r / δ_t stays at its
// initial ratio and translation and rotation reach their final resolution together.
//
// Rotation distance folds the shape's *continuous* symmetry (docs/design.md "Decisions": the pose
// of a shape that is invariant under a rotation cannot be observed along it):
//   - RotationFold::kNone      dist = geodesic angle between R and R' (SO(3), 3 DOF);
//   - RotationFold::kAxis      dist = angle between the world directions R·k and R'·k of the
//                               symmetry axis k (the quotient SO(3)/SO(2) = S², 2 DOF; exactly
//                               min over φ of angle(R, R'·Rk(φ)));
//   - RotationFold::kIsotropic dist = 0 and every rotation is the identity (0 DOF).
// Discrete symmetries are NOT folded: they show up as separate clusters, which the particle-set
// analysis recognises (paper §3.3). docs/estimate.md explains why the continuous part is folded.
//
// Thread-safety: PoseBallMetric is immutable after construction; all member functions are const
// and may be called from many threads, each with its own Rng.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/shape/shape.hpp"

namespace ugrasp::estimate {

/// Radii of an SE(3) product ball: metres and radians.
struct BallRadius {
  double translation = 0.0;
  double rotation = 0.0;
};

enum class RotationFold { kNone, kAxis, kIsotropic };

/// A rotation reduced to what the metric compares: the quaternion (kNone), the world direction
/// of the symmetry axis (kAxis), or nothing (kIsotropic).
struct RotationKey {
  Eigen::Vector4d v = Eigen::Vector4d::Zero();
};

class PoseBallMetric {
 public:
  /// The plain SE(3) metric (no folding).
  PoseBallMetric() = default;

  /// Folds the continuous part of `sym` when `fold_continuous` is true: an isotropic shape
  /// (sphere) gets kIsotropic, a shape with a continuous axis (cylinder) gets kAxis about it.
  PoseBallMetric(const Symmetry& sym, bool fold_continuous) {
    if (!fold_continuous) return;
    if (sym.isotropic) {
      fold_ = RotationFold::kIsotropic;
    } else if (sym.axis && sym.axis->norm() > 0.0) {
      fold_ = RotationFold::kAxis;
      axis_ = sym.axis->normalized();
      basis_u_ = axis_.unitOrthogonal();
      basis_v_ = axis_.cross(basis_u_);
    }
  }

  RotationFold fold() const { return fold_; }
  /// The folded symmetry axis in the object frame (kAxis only).
  const Vec3& axis() const { return axis_; }
  /// Degrees of freedom of the rotation part: 3, 2 or 0.
  int rotation_dof() const {
    return fold_ == RotationFold::kNone ? 3 : (fold_ == RotationFold::kAxis ? 2 : 0);
  }

  RotationKey key(const Quat& q) const {
    RotationKey k;
    if (fold_ == RotationFold::kNone) {
      k.v << q.w(), q.x(), q.y(), q.z();
    } else if (fold_ == RotationFold::kAxis) {
      k.v.head<3>() = q * axis_;
    }
    return k;
  }

  /// The threshold that close() compares against for rotation radius `radius` (rad): the cosine
  /// of the half angle for quaternions, of the angle for axis directions. Radii >= pi accept all.
  double cos_threshold(double radius) const {
    if (radius >= kPi) return -2.0;  // the whole space (no rounding at cos(pi) = -1)
    const double r = std::max(radius, 0.0);
    if (fold_ == RotationFold::kNone) return std::cos(0.5 * r);
    if (fold_ == RotationFold::kAxis) return std::cos(r);
    return -2.0;
  }

  /// A 3D image of a rotation for spatial hashing: the vector part of the quaternion with
  /// w >= 0 (kNone), the axis direction (kAxis), zero (kIsotropic). Two rotations within
  /// `radius` have images within image_cell(radius) in every coordinate — for kNone only up to
  /// the sign of the quaternion: a rotation whose |w| <= image_cell(radius) must also be filed
  /// under the negated image.
  Vec3 rotation_image(const RotationKey& k) const {
    if (fold_ == RotationFold::kNone) {
      const double sign = k.v[0] < 0.0 ? -1.0 : 1.0;
      return sign * Vec3(k.v[1], k.v[2], k.v[3]);
    }
    if (fold_ == RotationFold::kAxis) return k.v.head<3>();
    return Vec3::Zero();
  }
  /// The chord bound behind rotation_image: 2 sin(radius/4) for quaternions (the chord
  /// min ‖q ∓ q'‖ of rotations `radius` apart), 2 sin(radius/2) for axis directions; widened by
  /// a relative 1e-6 for rounding.
  double image_cell(double radius) const {
    const double r = std::min(std::max(radius, 0.0), kPi);
    const double chord =
        fold_ == RotationFold::kNone ? 2.0 * std::sin(0.25 * r) : 2.0 * std::sin(0.5 * r);
    return chord * (1.0 + 1e-6) + 1e-12;
  }

  /// dist(a, b) <= radius, with `threshold` = cos_threshold(radius). Exact, no acos.
  bool close(const RotationKey& a, const RotationKey& b, double threshold) const {
    if (fold_ == RotationFold::kNone) return std::abs(a.v.dot(b.v)) >= threshold;
    if (fold_ == RotationFold::kAxis) return a.v.head<3>().dot(b.v.head<3>()) >= threshold;
    return true;
  }

  /// The rotation distance (rad, [0, pi]) under this metric.
  double rotation_distance(const Quat& a, const Quat& b) const {
    if (fold_ == RotationFold::kNone) return rotation_angle(a, b);
    if (fold_ == RotationFold::kAxis) {
      const double c = (a * axis_).dot(b * axis_);
      return std::acos(std::clamp(c, -1.0, 1.0));
    }
    return 0.0;
  }

  /// The canonical rotation for this metric: identity when isotropic, else q itself.
  Quat canonical(const Quat& q) const {
    return fold_ == RotationFold::kIsotropic ? Quat::Identity() : q;
  }

  /// A rotation uniform in the rotation ball of radius `radius` about `centre` (uniform in the
  /// Haar measure of SO(3), or in area on S² for kAxis).
  ///  - kNone: a radius >= pi is all of SO(3): Shoemake's uniform rotation. Otherwise
  ///    centre·exp(ω) with ω uniform in the 3-ball of that radius, accepted with probability
  ///    (sin(θ/2)/(θ/2))², θ = |ω|, the Haar density in exponential coordinates relative to
  ///    Lebesgue measure (so the draw is uniform in the geodesic ball, not only in the tangent
  ///    space; the correction is 1 − θ²/12 for small θ). Never Euler-angle boxes.
  ///  - kAxis: the axis direction uniform on the spherical cap of angular radius `radius`
  ///    (cos θ uniform in [cos radius, 1], azimuth uniform), reached by centre·exp(θ e) with e a
  ///    unit vector perpendicular to the axis.
  ///  - kIsotropic: identity.
  Quat sample_rotation(const Quat& centre, double radius, Rng& rng) const {
    if (fold_ == RotationFold::kIsotropic) return Quat::Identity();
    if (fold_ == RotationFold::kAxis) {
      const double cos_theta = rng.uniform(std::cos(std::min(radius, kPi)), 1.0);
      const double psi = rng.uniform(0.0, 2.0 * kPi);
      const Vec3 e = std::cos(psi) * basis_u_ + std::sin(psi) * basis_v_;
      const double c = std::sqrt(std::max(0.0, 0.5 * (1.0 + cos_theta)));  // cos(θ/2)
      const double s = std::sqrt(std::max(0.0, 0.5 * (1.0 - cos_theta)));  // sin(θ/2)
      return (centre * Quat(c, s * e.x(), s * e.y(), s * e.z())).normalized();
    }
    if (radius >= kPi) return rng.rotation();
    for (;;) {
      const Vec3 w = uniform_in_ball(rng, radius);
      const double angle = w.norm();
      const double half = 0.5 * angle;
      const double s = std::sin(half);
      const double ratio = half < 1e-8 ? 1.0 : s / half;
      if (rng.uniform() >= ratio * ratio) continue;
      if (angle < 1e-12) return centre;
      const double f = s / angle;
      return (centre * Quat(std::cos(half), f * w.x(), f * w.y(), f * w.z())).normalized();
    }
  }

  /// A pose uniform in the ball of radius `r` about `centre` (translation uniform in the 3-ball,
  /// drawn before the rotation).
  Pose sample_pose(const Pose& centre, const BallRadius& r, Rng& rng) const {
    const Vec3 t = centre.translation + uniform_in_ball(rng, r.translation);
    const Quat q = sample_rotation(centre.rotation, r.rotation, rng);
    return Pose(q, t);
  }

  /// A point uniform in the 3-ball of radius r (rejection from the cube: 1.91 tries on average,
  /// no transcendental functions).
  static Vec3 uniform_in_ball(Rng& rng, double r) {
    for (;;) {
      const Vec3 u(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
      if (u.squaredNorm() <= 1.0) return r * u;
    }
  }

 private:
  RotationFold fold_ = RotationFold::kNone;
  Vec3 axis_ = Vec3::UnitZ();
  Vec3 basis_u_ = Vec3::UnitX();
  Vec3 basis_v_ = Vec3::UnitY();
};

}  // namespace ugrasp::estimate
