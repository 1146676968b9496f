// The pose-distribution stage in one call (paper §3): validate the input, remove the points on
// the scene's table and obstacles and thin a dense cloud (cloud_prior.hpp), run the Scaling
// Series with the likelihood of Eq. (4)–(6) (poses through the scene's boxes get no weight),
// analyse the particle set (§3.3) and test the best particle's fit (goodness_of_fit.hpp): a
// failed fit is never ready to grasp. Poses are sampled and measured about the model's centre
// and reported in the model's own frame (centred_shape.hpp), so a mesh whose origin lies far
// from its geometry is still inside V_0.
//
//   ugrasp::estimate::EstimateOptions opt;           // Appendix A defaults
//   auto est = ugrasp::estimate::estimate_pose(box, cloud.points, viewpoint, opt);
//   est.series.particles    weighted pose hypotheses (weights sum to 1)
//   est.analysis.mean       mean pose of the kept cluster, .covariance 6×6, .readiness
//
// Thread-safety: estimate_pose may run concurrently on different inputs; it uses
// options.series.threads worker threads. Lifetime: nothing is kept after it returns.
#pragma once

#include <atomic>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "ugrasp/core/error.hpp"
#include "ugrasp/core/point_set.hpp"
#include "ugrasp/estimate/centred_shape.hpp"
#include "ugrasp/estimate/cloud_prior.hpp"
#include "ugrasp/estimate/goodness_of_fit.hpp"
#include "ugrasp/estimate/likelihood.hpp"
#include "ugrasp/estimate/particle_analysis.hpp"
#include "ugrasp/estimate/scaling_series.hpp"
#include "ugrasp/shape/box.hpp"
#include "ugrasp/shape/cylinder.hpp"
#include "ugrasp/shape/shape.hpp"
#include "ugrasp/shape/sphere.hpp"
#include "ugrasp/shape/triangle_mesh.hpp"

namespace ugrasp::estimate {

struct EstimateOptions {
  LikelihoodOptions likelihood;
  ScalingSeriesParams series;
  AnalysisParams analysis;
  ThinningOptions thinning;
  ScenePrior scene;
  FitTestOptions fit;
};

struct PoseEstimate {
  ScalingSeriesResult series;
  ParticleAnalysis analysis;
  /// Points given, points removed as on the scene's boxes, whether the rest was thinned
  /// (ThinningOptions), the points the likelihood used and those that count per pose
  /// (⌈keep_fraction·m⌉).
  std::size_t input_points = 0;
  std::size_t scene_points_removed = 0;
  bool thinned = false;
  std::size_t points = 0;
  std::size_t kept_points = 0;
  /// The goodness-of-fit verdict on the best particle (consistent unless it failed).
  FitVerdict fit;
  /// The outlier fraction at the best particle, estimated by EM under the Gaussian–uniform
  /// mixture (likelihood.hpp; V from LikelihoodOptions::outlier_radius), whatever the model.
  double outlier_fraction_estimate = 0.0;
  /// The model's centre c in its frame (centred_shape.hpp): the poses were sampled about it and
  /// converted to the model's frame, X_model = X_centre · T(−c). Zero for a centred model.
  Vec3 model_centre = Vec3::Zero();
  double analysis_seconds = 0.0;
};

/// At least this many points: three non-collinear points fix a rigid pose (§5.3.3).
inline constexpr std::size_t kMinimumPoints = 3;

/// Throws ugrasp::InputError naming the field for every input the estimate cannot use: fewer
/// than kMinimumPoints points, a NaN/Inf coordinate (with its index), a non-finite viewpoint,
/// and any option out of its documented range. `cloud_name` names the cloud in messages.
void validate_estimate_input(const std::vector<Vec3>& points, const Vec3& viewpoint,
                             const EstimateOptions& options,
                             const std::string& cloud_name = "cloud");

/// Seconds on a monotonic clock (for timings).
double monotonic_seconds();

/// The noise model's largest standard deviation (m): σ·ray_stretch, or √λ_max(C).
double largest_noise_std(const SensorNoise& noise);

namespace detail {
/// Steps 1–2 of estimate_pose on their own: the points off the scene's boxes, then thinned.
/// Throws InputError("scene", ...) when fewer than kMinimumPoints remain.
std::vector<Vec3> prepare_cloud(const std::vector<Vec3>& points, const EstimateOptions& options,
                                PoseEstimate& out);
/// τ_n of iteration n (1-based) as the Scaling Series schedules it, max(1, (δ_t,0·zoomⁿ/δ*_t)²),
/// and 1 for the final cover (n > iterations): the mixture's noise inflation at that step.
double mixture_inflation(const ScalingSeriesParams& params, int n);
/// Marks `out` not ready when its fit failed.
void apply_fit_verdict(PoseEstimate& out);
/// EM for the mixture weight w given per-point potentials `e` and κ (likelihood.hpp):
/// w ← mean of w·κ / ((1 − w)·e^{−e_i/2} + w·κ), from w = 0.5 to a fixed point (1e-12).
double estimate_outlier_fraction(const std::vector<double>& e, double kappa);
/// The points the fit test counts: `kept` when `crossover` is infinite (trimming), else the
/// points with e_i below the mixture's crossover, but at least half of them (a cloud the best
/// pose mostly leaves unexplained must fail).
std::size_t fit_point_count(const std::vector<double>& e, std::size_t kept, double crossover);
}  // namespace detail

namespace detail {
/// Steps 3–5 of estimate_pose for `shape` (the model, or the model seen from its centre) on the
/// prepared `points`; fills `out`. Poses are of `shape`'s frame.
template <Shape S>
void estimate_in_frame(const S& shape, std::vector<Vec3> points, const Vec3& viewpoint,
                       const EstimateOptions& options, const ProgressFunction& progress,
                       PoseEstimate& out) {
  const PointCloudLikelihood<S> likelihood(shape, std::move(points), viewpoint, options.likelihood);
  out.points = likelihood.point_count();
  out.kept_points = likelihood.kept_count();
  const PoseBallMetric metric(shape.symmetry(), options.series.fold_continuous_symmetry);
  const Pose centre = options.series.initial_centre.value_or(barycentre_pose(likelihood.points()));
  if (options.likelihood.outlier_model == OutlierModel::kMixture) {
    // The mixture annealed by its noise (likelihood.hpp): iteration n's potential inflates C by
    // τ_n, set between iterations (progress runs on this thread after each one).
    std::atomic<double> inflation{mixture_inflation(options.series, 1)};
    const std::optional<PenetrationTest> inside =
        options.scene.boxes.empty()
            ? std::nullopt
            : std::optional<PenetrationTest>(
                  std::in_place, object_surface_samples(shape, options.scene.surface_samples),
                  shape.bounding_radius(), options.scene.boxes,
                  options.scene.penetration_tolerance);
    out.series = run_scaling_series(
        metric, centre,
        [&](const Pose& x) {
          if (inside && inside->penetrates(x)) return std::numeric_limits<double>::infinity();
          return likelihood.potential(x, inflation.load(std::memory_order_relaxed));
        },
        options.series,
        [&](int done, int total) {
          inflation.store(mixture_inflation(options.series, done + 1), std::memory_order_relaxed);
          if (progress) progress(done, total);
        });
  } else if (options.scene.boxes.empty()) {
    out.series = run_scaling_series(
        metric, centre, [&likelihood](const Pose& x) { return likelihood.potential(x); },
        options.series, progress);
  } else {
    const PenetrationTest inside(object_surface_samples(shape, options.scene.surface_samples),
                                 shape.bounding_radius(), options.scene.boxes,
                                 options.scene.penetration_tolerance);
    out.series = run_scaling_series(
        metric, centre,
        [&](const Pose& x) {
          return inside.penetrates(x) ? std::numeric_limits<double>::infinity()
                                      : likelihood.potential(x);
        },
        options.series, progress);
  }
  const double t0 = monotonic_seconds();
  AnalysisParams analysis = options.analysis;
  if (analysis.threads == 0) analysis.threads = options.series.threads;
  out.analysis = analyze_particles(out.series, shape.symmetry(), analysis);
  std::vector<double> e;
  likelihood.point_potentials(out.series.best.pose, e);
  out.outlier_fraction_estimate =
      detail::estimate_outlier_fraction(e, likelihood.outlier_density_ratio());
  const std::size_t fit_points =
      detail::fit_point_count(e, likelihood.kept_count(), likelihood.mixture_crossover());
  out.fit =
      fit_verdict(out.series.best.pose, e, fit_points, likelihood.points(), shape.bounding_radius(),
                  largest_noise_std(options.likelihood.noise), options.fit);
  apply_fit_verdict(out);
  out.analysis_seconds = monotonic_seconds() - t0;
}

/// Every pose of `out` (particles, best, support centres, cluster means, the mean and its
/// covariance) from the centre frame to the model frame, X · T(−centre) (centred_shape.hpp).
/// The spread's principal axes and the readiness stay those of the centre, the object's
/// physical position.
void centre_to_model_frame(PoseEstimate& out, const Vec3& centre);
}  // namespace detail

/// Scaling Series + analysis for `shape` (in its own frame) and `cloud` (world frame). The
/// poses are sampled and measured about the model's centre (centred_shape.hpp) and reported in
/// the model's own frame; options.series.initial_centre, if given, is a pose of the model frame.
template <Shape S, PointSet C>
PoseEstimate estimate_pose(const S& shape, const C& cloud, const Vec3& viewpoint,
                           const EstimateOptions& options = {},
                           const ProgressFunction& progress = {}) {
  std::vector<Vec3> points(point_count(cloud));
  for (std::size_t i = 0; i < points.size(); ++i) points[i] = point_at(cloud, i);
  validate_estimate_input(points, viewpoint, options);
  PoseEstimate out;
  points = detail::prepare_cloud(points, options, out);
  const Vec3 centre = model_centre(shape);
  out.model_centre = centre;
  if (centre == Vec3::Zero()) {  // the frame is the centre already: exactly as before
    detail::estimate_in_frame(shape, std::move(points), viewpoint, options, progress, out);
    return out;
  }
  EstimateOptions centred = options;
  if (options.series.initial_centre)
    centred.series.initial_centre = model_to_centre(*options.series.initial_centre, centre);
  detail::estimate_in_frame(CentredShape<S>(shape, centre), std::move(points), viewpoint, centred,
                            progress, out);
  detail::centre_to_model_frame(out, centre);
  return out;
}

// Explicit instantiation (as Sophus does): the stage's work for the four shapes of shape/, and for
// them seen from their centre, is compiled once, in src/estimate/explicit_instantiations.cpp. A
// translation unit that estimates a Box only instantiates the thin estimate_pose above; any other
// Shape type is instantiated where it is used, as before. The list is written once: prefixed
// `extern` here, with an empty prefix in explicit_instantiations.cpp.
#define UGRASP_ESTIMATE_IN_FRAME(PREFIX, S)                                                   \
  PREFIX template void detail::estimate_in_frame<S>(const S&, std::vector<Vec3>, const Vec3&, \
                                                    const EstimateOptions&,                   \
                                                    const ProgressFunction&, PoseEstimate&);  \
  PREFIX template void detail::estimate_in_frame<CentredShape<S>>(                            \
      const CentredShape<S>&, std::vector<Vec3>, const Vec3&, const EstimateOptions&,         \
      const ProgressFunction&, PoseEstimate&);
#define UGRASP_ESTIMATE_INSTANTIATIONS(PREFIX) \
  UGRASP_ESTIMATE_IN_FRAME(PREFIX, Box)        \
  UGRASP_ESTIMATE_IN_FRAME(PREFIX, Cylinder)   \
  UGRASP_ESTIMATE_IN_FRAME(PREFIX, Sphere)     \
  UGRASP_ESTIMATE_IN_FRAME(PREFIX, TriangleMesh)
UGRASP_ESTIMATE_INSTANTIATIONS(extern)

}  // namespace ugrasp::estimate
