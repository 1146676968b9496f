// Input validation for the pose-distribution stage (docs/design.md "Bad input": a clear InputError
// naming the field, never a crash).
#include "ugrasp/estimate/estimate.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ugrasp::estimate {
namespace {

std::string number(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

}  // namespace

Vec3 symmetric_centre(const Vec3& box_centre, const Symmetry& symmetry) {
  if (symmetry.isotropic) return Vec3::Zero();
  // The group average Σ g·c / |G| is fixed by every element of the finite group.
  Vec3 c = box_centre;
  if (symmetry.rotations.size() > 1) {
    c = Vec3::Zero();
    for (const Quat& g : symmetry.rotations) c += g * box_centre;
    c /= static_cast<double>(symmetry.rotations.size());
  }
  if (symmetry.axis) c = *symmetry.axis * symmetry.axis->dot(c);  // onto the continuous axis
  return c;
}

double largest_noise_std(const SensorNoise& n) {
  if (n.covariance)
    return std::sqrt(Eigen::SelfAdjointEigenSolver<Mat3>(*n.covariance).eigenvalues().maxCoeff());
  return n.sigma * n.ray_stretch;
}

namespace detail {
std::vector<Vec3> prepare_cloud(const std::vector<Vec3>& points, const EstimateOptions& options,
                                PoseEstimate& out) {
  out.input_points = points.size();
  std::vector<Vec3> off;
  const ScenePrior& scene = options.scene;
  if (!scene.boxes.empty()) {
    const double margin = scene.surface_sigmas * largest_noise_std(options.likelihood.noise);
    for (std::size_t i : points_off_boxes(points, scene.boxes, margin)) off.push_back(points[i]);
    out.scene_points_removed = points.size() - off.size();
    if (off.size() < kMinimumPoints)
      throw InputError(
          "scene", std::to_string(off.size()) + " of " + std::to_string(points.size()) +
                       " points lie off the table and obstacles (farther than " + number(margin) +
                       " m); the pose estimate needs at least " + std::to_string(kMinimumPoints));
  } else {
    off = points;
  }
  ThinnedCloud thin = thin_cloud(off, options.thinning.max_points);
  out.thinned = thin.thinned;
  return std::move(thin.points);
}

void centre_to_model_frame(PoseEstimate& out, const Vec3& centre) {
  ScalingSeriesResult& series = out.series;
  for (Particle& p : series.particles) p.pose = centre_to_model(p.pose, centre);
  series.best.pose = centre_to_model(series.best.pose, centre);
  for (Pose& x : series.support_centres) x = centre_to_model(x, centre);
  ParticleAnalysis& a = out.analysis;
  for (ParticleCluster& c : a.clusters) c.mean = centre_to_model(c.mean, centre);
  for (SummaryMode& m : a.summary.modes) m.mean = centre_to_model(m.mean, centre);
  // t_model = t − R·c with R = exp([ω]×)·R̄: δt_model = δt + [R̄c]×·ω to first order, so the
  // covariance in (x, y, z, rx, ry, rz) maps by J = [[I, [R̄c]×], [0, I]].
  Mat6 jacobian = Mat6::Identity();
  jacobian.block<3, 3>(0, 3) = skew(a.mean.rotation * centre);
  a.covariance = jacobian * a.covariance * jacobian.transpose();
  a.position_covariance = a.covariance.block<3, 3>(0, 0);
  a.mean = centre_to_model(a.mean, centre);
}

double mixture_inflation(const ScalingSeriesParams& params, int n) {
  if (n > params.iterations) return 1.0;
  const double ratio = params.initial_translation_radius * std::pow(params.zoom, n) /
                       params.final_translation_radius;
  return std::max(1.0, ratio * ratio);
}

double estimate_outlier_fraction(const std::vector<double>& e, double kappa) {
  if (e.empty()) return 0.0;
  double w = 0.5;
  for (int step = 0; step < 1000; ++step) {
    double sum = 0.0;
    for (double ei : e) sum += w * kappa / ((1.0 - w) * std::exp(-0.5 * ei) + w * kappa);
    const double next = sum / static_cast<double>(e.size());
    const bool done = std::abs(next - w) < 1e-12;
    w = next;
    if (done) break;
  }
  return w;
}

std::size_t fit_point_count(const std::vector<double>& e, std::size_t kept, double crossover) {
  if (!std::isfinite(crossover)) return kept;
  const auto inliers = static_cast<std::size_t>(
      std::count_if(e.begin(), e.end(), [&](double x) { return x < crossover; }));
  return std::max(inliers, (e.size() + 1) / 2);
}

void apply_fit_verdict(PoseEstimate& out) {
  if (out.fit.consistent) return;
  Readiness& r = out.analysis.readiness;
  r.ready = false;
  r.reason =
      "not ready: the cloud does not fit the model: " + out.fit.reason + " (" + r.reason + ")";
}
}  // namespace detail

double monotonic_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void validate_estimate_input(const std::vector<Vec3>& points, const Vec3& viewpoint,
                             const EstimateOptions& options, const std::string& cloud_name) {
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite())
      throw InputError(cloud_name,
                       "point " + std::to_string(i) + " has a non-finite coordinate (NaN or Inf)");
  if (points.size() < kMinimumPoints)
    throw InputError(cloud_name, std::to_string(points.size()) +
                                     " points; the pose estimate needs at least " +
                                     std::to_string(kMinimumPoints));
  if (!viewpoint.allFinite()) throw InputError("viewpoint", "must be three finite numbers");

  const SensorNoise& n = options.likelihood.noise;
  if (n.covariance) {
    const Mat3& c = *n.covariance;
    Eigen::SelfAdjointEigenSolver<Mat3> eig(c);
    if (!c.allFinite() || (c - c.transpose()).norm() > 1e-12 * c.norm() ||
        eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0.0))
      throw InputError("covariance", "must be a finite, symmetric, positive definite 3x3 matrix");
    if (n.ray_stretch != 1.0)
      throw InputError("ray-stretch", "applies to the isotropic sigma, not to a full covariance");
  } else if (!(n.sigma > 0.0) || !std::isfinite(n.sigma)) {
    throw InputError("sigma", "must be a positive number of metres (got " + number(n.sigma) + ")");
  }
  if (!(n.ray_stretch >= 1.0) || !std::isfinite(n.ray_stretch))
    throw InputError("ray-stretch",
                     "must be a finite number >= 1 (got " + number(n.ray_stretch) + ")");
  const double u = options.likelihood.unexplained_distance;
  if (!(u > 0.0) || !std::isfinite(u))
    throw InputError("unexplained-distance", "must be a positive number of metres");
  const double f = options.likelihood.keep_fraction;
  if (!(f > 0.0 && f <= 1.0))
    throw InputError("keep-fraction", "must be in (0, 1] (got " + number(f) + ")");
  const double w = options.likelihood.outlier_fraction;
  if (!(w > 0.0 && w < 1.0))
    throw InputError("outlier-fraction", "must be in (0, 1) (got " + number(w) + ")");
  const double r = options.likelihood.outlier_radius;
  if (!(r > 0.0 && r <= 100.0))
    throw InputError("outlier-radius", "must be in (0, 100] metres (got " + number(r) + ")");

  const ScalingSeriesParams& p = options.series;
  if (p.iterations < 1)
    throw InputError("iterations",
                     "must be a positive count (got " + std::to_string(p.iterations) + ")");
  if (p.per_neighborhood < 1)
    throw InputError("per-neighborhood",
                     "must be a positive count (got " + std::to_string(p.per_neighborhood) + ")");
  if (p.max_particles < 1) throw InputError("max-particles", "must be a positive count");
  if (p.max_final_particles < 1)
    throw InputError("max-final-particles", "must be a positive count");
  const std::size_t mp = options.thinning.max_points;
  if (mp != 0 && mp < kMinimumPoints)
    throw InputError("max-points", "must be 0 (never thin) or at least " +
                                       std::to_string(kMinimumPoints) + " (got " +
                                       std::to_string(mp) + ")");
  const ScenePrior& sc = options.scene;
  for (std::size_t i = 0; i < sc.boxes.size(); ++i) {
    const PriorBox& b = sc.boxes[i];
    const std::string name = "scene box " + (b.name.empty() ? std::to_string(i) : b.name);
    if (!b.pose.translation.allFinite() || !b.pose.rotation.coeffs().allFinite() ||
        !b.size.allFinite() || !(b.size.minCoeff() > 0.0))
      throw InputError(name, "needs a finite pose and positive sizes");
  }
  if (!(sc.surface_sigmas >= 0.0 && sc.surface_sigmas <= 100.0))
    throw InputError("options", "scene.surface_sigmas must be in [0, 100]");
  if (!(sc.penetration_tolerance >= 0.0 && sc.penetration_tolerance <= 1.0))
    throw InputError("options", "scene.penetration_tolerance must be in [0, 1] m");
  if (sc.surface_samples < 1 || sc.surface_samples > 100000)
    throw InputError("options", "scene.surface_samples must be in [1, 100000]");
  // Everything else has no command-line option: report the library's own message.
  try {
    validate(options.fit);
    validate(p);
    validate(options.analysis);
  } catch (const std::invalid_argument& e) {
    throw InputError("options", e.what());
  }
}

}  // namespace ugrasp::estimate
