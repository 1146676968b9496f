// Closed-form distances used as exact answers (capsule-capsule) or cheap lower bounds (before an
// FCL query) by the closing simulation. Private to src/grasp/.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "ugrasp/core/pose.hpp"

namespace ugrasp::grasp::detail {

/// Distance from point p to segment a-b.
inline double point_segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

/// Distance between segments p0-p1 and q0-q1 (the closest pair of points, clamped to both
/// segments; degenerate segments are points).
inline double segment_segment_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0,
                                       const Vec3& q1) {
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kTiny = 1e-18;
  double s = 0.0, t = 0.0;
  if (a <= kTiny && e <= kTiny) return r.norm();
  if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      // Closest point on the infinite lines, clamped to the first segment (parallel lines: any s).
      s = denom > kTiny * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p0 + s * d1 - (q0 + t * d2)).norm();
}

/// Distance from point p to a solid box of half sides `half` at `pose` (0 inside).
inline double point_box_distance(const Vec3& p, const Pose& pose, const Vec3& half) {
  const Vec3 local = pose.inverse_apply(p);
  return (local.cwiseAbs() - half).cwiseMax(0.0).norm();
}

/// Distance from the segment a + t (b - a), t in [0, 1], to the solid box |x_i| <= half_i about
/// the origin (0 when they meet), and a minimising t. Exact, no iteration: the squared distance
/// Σ_i max(|a_i + t d_i| - half_i, 0)² is a convex piecewise quadratic of t whose pieces end
/// where a coordinate crosses ±half_i (at most 6 breaks), so each piece's minimum is closed-form.
struct SegmentBoxDistance {
  double distance = 0.0;
  double t = 0.0;
};
inline SegmentBoxDistance segment_box_distance(const Vec3& a, const Vec3& b, const Vec3& half) {
  const Vec3 d = b - a;
  // The piece ends, 0, the breaks inside (0, 1), then 1 (the unused slots too: sorted last).
  std::array<double, 8> cuts;
  cuts.fill(1.0);
  cuts[0] = 0.0;
  int n = 2;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) continue;
    for (const double face : {half[i], -half[i]}) {
      const double t = (face - a[i]) / d[i];
      if (t > 0.0 && t < 1.0) cuts[n++] = t;
    }
  }
  std::sort(cuts.begin(), cuts.end());
  const auto excess2 = [&](double t) {
    return ((a + t * d).cwiseAbs() - half).cwiseMax(0.0).squaredNorm();
  };
  SegmentBoxDistance best{std::numeric_limits<double>::infinity(), 0.0};
  for (int k = 0; k + 1 < n; ++k) {
    const double lo = cuts[k], hi = cuts[k + 1];
    // On this piece the coordinates outside the slab, and their side, are fixed: the squared
    // distance is Σ (c_i + t d_i)² over them, c_i = a_i ∓ half_i.
    const Vec3 mid = a + 0.5 * (lo + hi) * d;
    double qa = 0.0, qb = 0.0;
    for (int i = 0; i < 3; ++i) {
      if (std::abs(mid[i]) <= half[i]) continue;
      const double c = mid[i] > 0.0 ? a[i] - half[i] : a[i] + half[i];
      qa += d[i] * d[i];
      qb += c * d[i];
    }
    const double t = qa > 0.0 ? std::clamp(-qb / qa, lo, hi) : lo;
    const double f = excess2(t);
    // Convex: once a piece's minimum is above the best one, so are all later pieces'.
    if (f > best.distance) break;
    best = {f, t};
    if (f == 0.0) break;
  }
  best.distance = std::sqrt(best.distance);
  return best;
}

/// A lower bound of the distance between two solid boxes (half sides ha at pose a, hb at pose
/// b): the largest gap between their projections on the 15 separating-axis candidates (the
/// face normals and the edge cross products); <= 0 when none separates them.
inline double box_box_separation(const Pose& a, const Vec3& ha, const Pose& b, const Vec3& hb) {
  const Mat3 ra = a.rotation.toRotationMatrix(), rb = b.rotation.toRotationMatrix();
  const Vec3 t = b.translation - a.translation;
  double best = -std::numeric_limits<double>::infinity();
  const auto gap = [&](const Vec3& axis) {
    const double n = axis.norm();
    if (n < 1e-9) return;  // parallel edges: their face normals are tested
    const Vec3 u = axis / n;
    const double reach =
        ha.dot((ra.transpose() * u).cwiseAbs()) + hb.dot((rb.transpose() * u).cwiseAbs());
    best = std::max(best, std::abs(t.dot(u)) - reach);
  };
  for (int i = 0; i < 3; ++i) {
    gap(ra.col(i));
    gap(rb.col(i));
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) gap(ra.col(i).cross(rb.col(j)));
  return best;
}

/// min over t in [0, 1] of f(a + t (b - a)) for a convex f (the distance to a convex solid is
/// convex along a line): golden-section search to |Δt| ≤ 1e-5 of the segment, then the better
/// end point. Within 1e-5 of the segment length (0.3 µm on a phalanx) times f's slope.
template <class F>
double min_along_segment(const Vec3& a, const Vec3& b, F&& f) {
  constexpr double kInvPhi = 0.6180339887498949;
  double lo = 0.0, hi = 1.0;
  double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
  const Vec3 d = b - a;
  double f1 = f(a + x1 * d), f2 = f(a + x2 * d);
  double best = std::min(f(a), f(b));
  if (d.squaredNorm() < 1e-24) return best;
  while (hi - lo > 1e-5) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kInvPhi * (hi - lo);
      f1 = f(a + x1 * d);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kInvPhi * (hi - lo);
      f2 = f(a + x2 * d);
    }
    if (f1 <= 0.0 || f2 <= 0.0) return 0.0;  // the segment enters the solid
  }
  return std::min({best, f1, f2});
}

/// Distance from p to a solid cylinder of radius r and half height h about the z axis.
inline double point_cylinder_distance(const Vec3& p, double r, double h) {
  const double dr = std::max(std::sqrt(p.x() * p.x() + p.y() * p.y()) - r, 0.0);
  const double dz = std::max(std::abs(p.z()) - h, 0.0);
  return std::sqrt(dr * dr + dz * dz);
}

}  // namespace ugrasp::grasp::detail
