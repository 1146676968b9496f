// Working with a shape's symmetries (Symmetry in shape.hpp): folding poses that describe the same
// physical placement of a symmetric object, and measuring rotation errors "modulo symmetry".
//
// A symmetry element S acts in the object frame (S maps the shape onto itself about its origin),
// so the pose (R, t) and the pose (R S, t) place the same set of surface points in the world. The
// class of R is {R S Rk(phi) : S in rotations, phi real} with k the continuous axis (if any), or
// all of SO(3) for an isotropic shape.
//
// Pure functions; thread-safe.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/shape/shape.hpp"

namespace ugrasp {

/// The pose with the same surface in the world: (R S, t).
inline Pose apply_symmetry(const Pose& pose, const Quat& element) {
  return Pose(pose.rotation * element, pose.translation);
}

/// The poses pose * S for every S of the discrete group (identity first). The continuous axis and
/// isotropy are not enumerated (use closest_symmetric_rotation to pick a representative).
inline std::vector<Pose> symmetric_poses(const Pose& pose, const Symmetry& sym) {
  std::vector<Pose> out;
  out.reserve(sym.rotations.size());
  for (const Quat& s : sym.rotations) out.push_back(apply_symmetry(pose, s));
  return out;
}

namespace detail {

/// For m = a^-1 b S: the largest |w| of m Rk(phi) over phi (the cosine of half the smallest
/// residual angle) and the half angle t = phi / 2 that reaches it. With m Rk(phi) written out,
/// w(t) = m.w cos t - (m.vec . k) sin t, whose largest magnitude is the norm of (m.w, m.vec . k).
struct AxisFold {
  double cos_half;
  double half_phi;
};
inline AxisFold fold_about_axis(const Quat& m, const Vec3& axis) {
  const double A = m.w(), B = -m.vec().dot(axis.normalized());
  return {std::sqrt(A * A + B * B), std::atan2(B, A)};
}

}  // namespace detail

/// The smallest geodesic angle (rad, [0, pi]) between rotation a and any rotation equivalent to
/// b under `sym`: min over S and phi of angle(a, b S Rk(phi)). 0 for an isotropic shape. With a
/// continuous axis k this is the angle between the world directions a k and b S k, minimised
/// over S.
inline double rotation_error_modulo_symmetry(const Quat& a, const Quat& b, const Symmetry& sym) {
  if (sym.isotropic) return 0.0;
  const Quat ai = a.normalized().conjugate();
  const Quat bn = b.normalized();
  double best = 0.0;  // largest |cos(angle / 2)|
  for (const Quat& s : sym.rotations) {
    const Quat m = ai * bn * s;
    const double c = sym.axis ? detail::fold_about_axis(m, *sym.axis).cos_half : std::abs(m.w());
    best = std::max(best, c);
  }
  return 2.0 * std::acos(std::min(1.0, best));
}

/// The rotation equivalent to q under `sym` that is closest to `reference`, with the sign of
/// its quaternion chosen so that its dot product with `reference` is >= 0 (ready for averaging).
/// Returns `reference` itself for an isotropic shape. Ties go to the first group element.
inline Quat closest_symmetric_rotation(const Quat& reference, const Quat& q, const Symmetry& sym) {
  const Quat ref = reference.normalized();
  if (sym.isotropic) return ref;
  const Quat qn = q.normalized();
  const Quat ri = ref.conjugate();
  double best = -1.0;
  Quat out = qn;
  for (const Quat& s : sym.rotations) {
    Quat cand = qn * s;
    double c;
    if (sym.axis) {
      const detail::AxisFold f = detail::fold_about_axis(ri * cand, *sym.axis);
      const Vec3 k = sym.axis->normalized();
      cand = cand * Quat(std::cos(f.half_phi), std::sin(f.half_phi) * k.x(),
                         std::sin(f.half_phi) * k.y(), std::sin(f.half_phi) * k.z());
      c = f.cos_half;
    } else {
      c = std::abs((ri * cand).w());
    }
    if (c > best + 1e-15) best = c, out = cand;
  }
  if (out.dot(ref) < 0.0) out.coeffs() = -out.coeffs();
  return out.normalized();
}

}  // namespace ugrasp
