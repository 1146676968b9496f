// Synthetic measurements: the sparse, noisy, non-uniform point cloud the paper describes (§1, §3,
// §5.3, Fig. 2 and 4), for tests, benchmarks and `ugrasp synth`. The model, in full
// (docs/synth.md):
//
//  1. M = options.points measurements; K = round(outlier_fraction * M) of them are outliers and
//     M - K are surface measurements. Which indices are outliers is drawn at random.
//  2. A surface measurement starts from a surface point x (object frame) with outward normal n
//     that is visible from the viewpoint v (object frame): n . (v - x) > 0 (docs/design.md
//     "Visibility"), and, when `occlusion` is on and the shape is a triangle mesh, not hidden:
//     the open segment from x to v crosses no triangle (exact ray-triangle tests; convex shapes
//     need none; other user shapes get the facing test only).
//  3. Its density over that visible surface is proportional to
//        w(x) = exp( kd * (n . b) + kv * (n . u(x)) ),   u(x) = (v - x) / |v - x|,
//     b = bias.direction (object frame), kd = bias.direction_strength, kv = bias.view_strength.
//     kd > 0 puts most points on the faces whose normal is nearest b (texture on one face, the
//     paper's "most points on the front face"); kv > 0 favours surface seen face-on over grazing
//     surface (stereo matches fewer features on foreshortened faces). Sampling is exact: draws
//     uniform by area (Shape::sample_surface), kept if visible, then accepted with probability
//     w(x) / exp(kd + kv) <= 1.
//  4. The measurement is d = pose * x + e, e ~ N(0, C) with C = sigma^2 (I + (s^2 - 1) r r^T),
//     r the unit viewing ray from the viewpoint to the point and s = depth_stretch (s = 1:
//     isotropic, docs/design.md "Sensor noise"; the paper tried doubling the depth variance, s =
//     sqrt 2).
//  5. An outlier is uniform in the axis-aligned world box that holds the posed shape's bounding
//     box, grown by outlier_margin on every side.
//
// Determinism: the result depends only on (shape, pose, viewpoint, options); surface
// measurement j uses Rng(seed).stream(j), outlier k stream(2^40 + k), the outlier slots
// stream(2^41), so the points do not depend on evaluation order and changing the outlier count
// does not move the surface measurements.
//
// Thread-safety: make_synthetic_cloud only reads the shape (const queries); it may run
// concurrently on one shape. Errors (bad options, nothing visible) are ugrasp::InputError naming
// the option field.
#pragma once

#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "ugrasp/core/error.hpp"
#include "ugrasp/core/pose.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/shape/shape.hpp"

namespace ugrasp::synth {

/// Where the measured points concentrate (item 3 above).
struct DensityBias {
  /// b: the favoured outward-normal direction in the object frame (normalised on use; must not
  /// be zero when direction_strength > 0).
  Vec3 direction = Vec3::UnitX();
  /// kd >= 0. 0 = no directional bias. With kd = 3 a face whose normal is b gets e^3 = 20 times
  /// the density of a face perpendicular to b. Range [0, 20].
  double direction_strength = 0.0;
  /// kv >= 0. 0 = none. Range [0, 20].
  double view_strength = 0.0;
};

struct SynthOptions {
  /// M, the number of measurements, in [1, 10^7]. The paper's clouds have 8-25 points (§5.3).
  std::size_t points = 20;
  /// Noise standard deviation per axis, metres (>= 0). 0.005 is the paper's C (docs/design.md
  /// "Sensor noise", §5.2 Eq. (11)); 0 gives the paper's noise-free "perfect measurements" (§5.4).
  double sigma = 0.005;
  /// s > 0: the standard deviation along the viewing ray is s * sigma. 1 = isotropic.
  double depth_stretch = 1.0;
  /// Fraction of outliers in [0, 1]; K = round(fraction * M).
  double outlier_fraction = 0.0;
  /// Growth of the outlier box beyond the object's bounding box, metres, in [0, 100] (the upper
  /// bound keeps the box, and float output, finite; scenes are a few metres).
  double outlier_margin = 0.03;
  DensityBias bias;
  /// Reject mesh points hidden by other triangles (item 2). No effect on convex primitives.
  bool occlusion = true;
  std::uint64_t seed = 1;
  /// Budget of surface draws (sample_surface calls) for the whole cloud; 0 = automatic,
  /// 10^6 + 10^3 * M (so at most ~1000 draws per point once M is large; the paper-like settings
  /// of docs/synth.md need 2-7). Running out means almost nothing is visible or the bias favours
  /// invisible faces: an InputError, never a hang. Once 10^6 draws are made, the run also stops
  /// as soon as the acceptance rate seen so far projects past the budget, so a hopeless request
  /// for millions of points fails in about a second instead of running for hours.
  std::uint64_t max_draws = 0;
};

struct SyntheticCloud {
  /// The M measurements, world frame.
  std::vector<Vec3> points;
  /// Per measurement: true for an outlier.
  std::vector<bool> is_outlier;
  /// Indices of the outliers, ascending.
  std::vector<std::size_t> outlier_indices;
  /// Per measurement, the noise-free surface point (world frame) it was made from; for an
  /// outlier, the outlier itself.
  std::vector<Vec3> surface_points;
  /// Per measurement, the outward surface normal at surface_points (world frame); zero for an
  /// outlier.
  std::vector<Vec3> surface_normals;

  Pose pose;       ///< object pose: p_world = pose * p_object
  Vec3 viewpoint;  ///< world frame
  SynthOptions options;
  std::uint64_t surface_draws = 0;  ///< sample_surface calls made
  std::uint64_t occluded = 0;       ///< visible-facing draws rejected as hidden (meshes)
};

/// Exact segment-vs-triangles occlusion for triangle meshes (src/synth/occlusion.cpp).
/// Immutable after construction; `hidden` is thread-safe.
class MeshOccluder {
 public:
  MeshOccluder(const std::vector<Vec3>& vertices,
               const std::vector<std::array<std::int32_t, 3>>& triangles);
  /// Whether the open segment from surface point x to viewpoint v (same frame) crosses a
  /// triangle farther than `start_gap` (m) from x (the gap skips x's own triangle).
  bool hidden(const Vec3& x, const Vec3& v, double start_gap = 1e-9) const;

 private:
  struct Tri {
    Vec3 a, e1, e2;
  };
  std::vector<Tri> tris_;
};

namespace detail {

/// Throws InputError("synth", ...) naming the offending field.
void validate(const SynthOptions& o, const Pose& pose, const Vec3& viewpoint);

/// Outlier slots: `count` distinct indices of [0, total), ascending.
std::vector<std::size_t> choose_outlier_slots(std::size_t total, std::size_t count, Rng rng);

/// A shape that exposes its triangles (ugrasp::TriangleMesh, or a user's mesh type): such shapes
/// get the exact occlusion test.
template <class S>
concept TriangleSoup = requires(const S& s) {
  { s.vertices() } -> std::convertible_to<const std::vector<Vec3>&>;
  { s.triangles() } -> std::convertible_to<const std::vector<std::array<std::int32_t, 3>>&>;
};

}  // namespace detail

template <Shape S>
SyntheticCloud make_synthetic_cloud(const S& shape, const Pose& pose, const Vec3& viewpoint,
                                    const SynthOptions& options) {
  detail::validate(options, pose, viewpoint);
  SyntheticCloud out;
  out.pose = pose;
  out.viewpoint = viewpoint;
  out.options = options;

  const std::size_t m = options.points;
  const auto n_out =
      static_cast<std::size_t>(std::llround(options.outlier_fraction * static_cast<double>(m)));
  const Vec3 v_obj = pose.inverse_apply(viewpoint);
  const Vec3 b =
      options.bias.direction_strength > 0.0 ? options.bias.direction.normalized() : Vec3::UnitX();
  const double kd = options.bias.direction_strength, kv = options.bias.view_strength;
  const std::uint64_t budget =
      options.max_draws ? options.max_draws : 1000000ull + 1000ull * static_cast<std::uint64_t>(m);
  constexpr std::uint64_t kRateSample = 1000000;  // draws before the rate projection is trusted

  std::optional<MeshOccluder> occluder;
  if constexpr (detail::TriangleSoup<S>) {
    if (options.occlusion) occluder.emplace(shape.vertices(), shape.triangles());
  }

  const Rng base(options.seed);
  const std::vector<std::size_t> slots =
      detail::choose_outlier_slots(m, n_out, base.stream(1ull << 41));
  out.points.resize(m);
  out.surface_points.resize(m);
  out.surface_normals.assign(m, Vec3::Zero());
  out.is_outlier.assign(m, false);
  for (std::size_t k : slots) out.is_outlier[k] = true;
  out.outlier_indices = slots;

  const Mat3 R = pose.matrix();
  std::size_t next_surface = 0;  // index of the next surface measurement (stream j)
  std::uint64_t visible_draws = 0;
  std::size_t next_outlier = 0;
  // The outlier box: the posed bounding box's world AABB, grown by the margin (item 5).
  const Eigen::AlignedBox3d local = shape.bounding_box();
  Eigen::AlignedBox3d world;
  for (int c = 0; c < 8; ++c) {
    world.extend(pose * local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
  }
  const Vec3 lo = world.min() - Vec3::Constant(options.outlier_margin);
  const Vec3 hi = world.max() + Vec3::Constant(options.outlier_margin);

  for (std::size_t i = 0; i < m; ++i) {
    if (out.is_outlier[i]) {
      Rng r = base.stream((1ull << 40) + next_outlier++);
      const Vec3 p(r.uniform(lo.x(), hi.x()), r.uniform(lo.y(), hi.y()), r.uniform(lo.z(), hi.z()));
      out.points[i] = p;
      out.surface_points[i] = p;
      continue;
    }
    Rng r = base.stream(next_surface++);
    SurfacePoint s;
    bool accepted = false;
    while (!accepted) {
      // Surface points accepted so far (this one is in progress), and what the rate seen so far
      // projects for all of them: checked every 2^16 draws once the rate is well sampled.
      const auto accepted_so_far = static_cast<double>(next_surface - 1);
      const bool hopeless =
          (out.surface_draws & 0xFFFF) == 0 && out.surface_draws >= kRateSample &&
          static_cast<double>(out.surface_draws) * static_cast<double>(m - n_out) >
              static_cast<double>(budget) * std::max(accepted_so_far, 1.0);
      if (out.surface_draws >= budget || hopeless) {
        throw InputError(
            "synth", visible_draws == 0
                         ? "no surface point faces the viewpoint (is the viewpoint inside the "
                           "object?) in " +
                               std::to_string(out.surface_draws) + " surface draws"
                         : "the visibility, occlusion and bias tests rejected almost every one "
                           "of " +
                               std::to_string(out.surface_draws) + " surface draws (" +
                               std::to_string(next_surface - 1) + " of " +
                               std::to_string(m - n_out) + " surface points made, draw budget " +
                               std::to_string(budget) +
                               "); lower the bias strengths or point the bias direction at a "
                               "visible face");
      }
      ++out.surface_draws;
      s = shape.sample_surface(r);
      if (!faces_viewpoint(s.point, s.normal, v_obj)) continue;  // item 2
      ++visible_draws;
      // Item 3: accept with probability exp(kd (n.b - 1) + kv (n.u - 1)).
      const double log_accept =
          kd * (s.normal.dot(b) - 1.0) +
          (kv > 0.0 ? kv * (s.normal.dot((v_obj - s.point).normalized()) - 1.0) : 0.0);
      if (log_accept < 0.0 && r.uniform() >= std::exp(log_accept)) continue;
      if (occluder && occluder->hidden(s.point, v_obj)) {
        ++out.occluded;
        continue;
      }
      accepted = true;
    }
    const Vec3 x = pose * s.point;
    const Vec3 n = R * s.normal;
    // Item 4: e = sigma g + sigma (s - 1) (g . ray) ray, g ~ N(0, I).
    const Vec3 g(r.normal(), r.normal(), r.normal());
    Vec3 e = options.sigma * g;
    if (options.depth_stretch != 1.0) {
      const Vec3 ray = (x - viewpoint).normalized();
      e += options.sigma * (options.depth_stretch - 1.0) * g.dot(ray) * ray;
    }
    out.points[i] = x + e;
    out.surface_points[i] = x;
    out.surface_normals[i] = n;
  }
  return out;
}

/// The truth record as JSON text (`"format": "ugrasp.truth/1"`, docs/synth.md): shape SPEC,
/// pose, viewpoint, the options, outlier indices, per-point noise-free surface points, counts.
/// `shape_spec` is the SPEC as given (e.g. an object file path), `shape_model` the exact model
/// (ugrasp::describe, e.g. "box:0.055,0.035,0.085"); `cloud_file` is recorded as given. Empty
/// strings are allowed.
std::string truth_to_json(const SyntheticCloud& cloud, const std::string& shape_spec,
                          const std::string& cloud_file, const std::string& shape_model = "");

/// What a truth file records, read back (for evaluation).
struct SyntheticTruth {
  std::string shape_spec;
  std::string shape_model;
  std::string cloud_file;
  Pose pose;
  Vec3 viewpoint = Vec3::Zero();
  SynthOptions options;
  std::vector<std::size_t> outlier_indices;
  std::vector<Vec3> surface_points;
};

/// Reads a truth file written by truth_to_json; InputError names the file and the field.
SyntheticTruth read_truth_file(const std::string& path);

}  // namespace ugrasp::synth
