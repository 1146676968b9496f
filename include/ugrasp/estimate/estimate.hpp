// The pose-distribution stage in one call (paper §3): validate the input, run the Scaling
// Series with the likelihood of Eq. (4)–(6), analyse the particle set (§3.3).
//
//   ugrasp::estimate::EstimateOptions opt;           // Appendix A defaults
//   auto est = ugrasp::estimate::estimate_pose(box, cloud.points, viewpoint, opt);
//   est.series.particles    weighted pose hypotheses (weights sum to 1)
//   est.analysis.mean       mean pose of the kept cluster, .covariance 6×6, .readiness
//
// Thread-safety: estimate_pose may run concurrently on different inputs; it uses
// options.series.threads worker threads. Lifetime: nothing is kept after it returns.
#pragma once

#include <string>
#include <vector>

#include "ugrasp/core/error.hpp"
#include "ugrasp/core/point_set.hpp"
#include "ugrasp/estimate/likelihood.hpp"
#include "ugrasp/estimate/particle_analysis.hpp"
#include "ugrasp/estimate/scaling_series.hpp"
#include "ugrasp/shape/shape.hpp"

namespace ugrasp::estimate {

struct EstimateOptions {
  LikelihoodOptions likelihood;
  ScalingSeriesParams series;
  AnalysisParams analysis;
};

struct PoseEstimate {
  ScalingSeriesResult series;
  ParticleAnalysis analysis;
  /// Points in the cloud and points that count per pose (⌈keep_fraction·m⌉).
  std::size_t points = 0;
  std::size_t kept_points = 0;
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

/// Scaling Series + analysis for `shape` (in its own frame) and `cloud` (world frame).
template <Shape S, PointSet C>
PoseEstimate estimate_pose(const S& shape, const C& cloud, const Vec3& viewpoint,
                           const EstimateOptions& options = {},
                           const ProgressFunction& progress = {}) {
  std::vector<Vec3> points(point_count(cloud));
  for (std::size_t i = 0; i < points.size(); ++i) points[i] = point_at(cloud, i);
  validate_estimate_input(points, viewpoint, options);
  const PointCloudLikelihood<S> likelihood(shape, std::move(points), viewpoint, options.likelihood);
  PoseEstimate out;
  out.points = likelihood.point_count();
  out.kept_points = likelihood.kept_count();
  out.series = scaling_series(likelihood, options.series, progress);
  const double t0 = monotonic_seconds();
  AnalysisParams analysis = options.analysis;
  if (analysis.threads == 0) analysis.threads = options.series.threads;
  out.analysis = analyze_particles(out.series, shape.symmetry(), analysis);
  out.analysis_seconds = monotonic_seconds() - t0;
  return out;
}

}  // namespace ugrasp::estimate
