// SE(3) poses and SO(3) helpers shared by every stage.
//
// Convention (docs/design.md "Units and frames"): a Pose maps object-frame points into the world,
// p_world = R * p_object + t. SI units: metres and radians. Quaternions are Eigen's
// (w, x, y, z) constructor order; JSON writes [w, x, y, z].
//
// Thread-safety: all functions are pure; Pose is a value type.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace ugrasp {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

inline constexpr double kPi = 3.14159265358979323846;

/// Rigid transform: p_world = rotation * p_object + translation.
struct Pose {
  Quat rotation = Quat::Identity();
  Vec3 translation = Vec3::Zero();

  Pose() = default;
  Pose(const Quat& q, const Vec3& t) : rotation(q.normalized()), translation(t) {}
  static Pose identity() { return {}; }

  Vec3 operator*(const Vec3& p) const { return rotation * p + translation; }
  Pose operator*(const Pose& o) const {
    return Pose(rotation * o.rotation, rotation * o.translation + translation);
  }
  Pose inverse() const {
    const Quat qi = rotation.conjugate();
    return Pose(qi, -(qi * translation));
  }
  /// Maps a world point into this pose's frame: R^T (p - t).
  Vec3 inverse_apply(const Vec3& p) const { return rotation.conjugate() * (p - translation); }
  Mat3 matrix() const { return rotation.toRotationMatrix(); }
  Eigen::Isometry3d isometry() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = matrix();
    T.translation() = translation;
    return T;
  }
  static Pose from_isometry(const Eigen::Isometry3d& T) {
    return Pose(Quat(T.linear()), T.translation());
  }
};

/// Rotation vector (axis * angle, angle in [0, pi]) of a unit quaternion: the SO(3) log map.
inline Vec3 log_so3(const Quat& q_in) {
  Quat q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // short way round
  const Vec3 v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;  // first order: angle ~ 2 s
  const double angle = 2.0 * std::atan2(s, q.w());
  return v * (angle / s);
}

/// SO(3) exp map: the unit quaternion of rotation vector w.
inline Quat exp_so3(const Vec3& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Quat(1.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()).normalized();
  const double s = std::sin(0.5 * angle) / angle;
  return Quat(std::cos(0.5 * angle), s * w.x(), s * w.y(), s * w.z());
}

/// Geodesic angle (rad, in [0, pi]) between two rotations.
inline double rotation_angle(const Quat& a, const Quat& b) {
  const double d = std::abs(a.normalized().dot(b.normalized()));
  return 2.0 * std::acos(std::min(1.0, d));
}

/// Skew-symmetric matrix [v]x with [v]x u = v x u.
inline Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace ugrasp
