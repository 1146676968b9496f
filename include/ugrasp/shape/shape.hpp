// The shape-model concept: what every stage needs to know about an object of known shape.
//
// All queries are in the shape's own frame (docs/design.md "Object frames"). A model is immutable
// once built, so const queries are thread-safe; a model must outlive the estimators that use it.
//
// A user can bring their own shape: any type satisfying `ugrasp::Shape` works with the
// likelihood, the Scaling Series and the synthetic cloud generator.
#pragma once

#include <Eigen/Geometry>
#include <concepts>
#include <optional>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/core/random.hpp"

namespace ugrasp {

/// A point on the surface with its outward unit normal. `found` is false when a query has no
/// answer (e.g. no surface point faces the viewpoint because the viewpoint is inside).
struct SurfacePoint {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  bool found = true;
};

/// The rotations that map the shape onto itself (in its own frame, about its origin).
struct Symmetry {
  /// A finite rotation group, identity first (e.g. the box's 4, the cylinder's {I, Rx(pi)}).
  std::vector<Quat> rotations{Quat::Identity()};
  /// A continuous rotation axis (unit, through the origin), e.g. the cylinder's z.
  std::optional<Vec3> axis;
  /// Every rotation about the origin is a symmetry (the sphere).
  bool isotropic = false;
};

/// Visible means the outward normal faces the viewpoint: n . (viewpoint - x) > 0 (docs/design.md
/// "Visibility"). Exact for convex shapes.
inline bool faces_viewpoint(const Vec3& x, const Vec3& n, const Vec3& viewpoint) {
  return n.dot(viewpoint - x) > 0.0;
}

// clang-format off
template <class S>
concept Shape = requires(const S& s, const Vec3& q, const Vec3& viewpoint, Rng& rng) {
  /// Closest surface point to q, with its outward normal.
  { s.closest(q) } -> std::same_as<SurfacePoint>;
  /// Closest surface point to q among those facing `viewpoint` (Eq. 4's x0_i).
  { s.closest_visible(q, viewpoint) } -> std::same_as<SurfacePoint>;
  /// A surface point drawn uniformly by area.
  { s.sample_surface(rng) } -> std::same_as<SurfacePoint>;
  /// Total surface area (m^2).
  { s.area() } -> std::convertible_to<double>;
  /// Radius of a sphere about the origin enclosing the shape.
  { s.bounding_radius() } -> std::convertible_to<double>;
  /// Axis-aligned bounding box in the shape frame.
  { s.bounding_box() } -> std::same_as<Eigen::AlignedBox3d>;
  { s.symmetry() } -> std::convertible_to<const Symmetry&>;
};
// clang-format on

/// True for shapes whose closest-point queries cost far more than a bounding-box test (meshes):
/// callers may then spend a cheap lower bound to skip queries whose answer cannot matter
/// (estimate/likelihood.hpp). Specialised next to such shapes.
template <class S>
inline constexpr bool kCostlyQueries = false;

/// A surface point drawn uniformly among the points visible from `viewpoint` (by rejection;
/// returns found = false after `max_tries` misses, e.g. when the viewpoint is inside).
template <Shape S>
SurfacePoint sample_visible(const S& shape, const Vec3& viewpoint, Rng& rng,
                            int max_tries = 10000) {
  for (int i = 0; i < max_tries; ++i) {
    SurfacePoint p = shape.sample_surface(rng);
    if (faces_viewpoint(p.point, p.normal, viewpoint)) return p;
  }
  SurfacePoint none;
  none.found = false;
  return none;
}

}  // namespace ugrasp
