// Input validation for the pose-distribution stage (docs/design.md "Bad input": a clear InputError
// naming the field, never a crash).
#include "ugrasp/estimate/estimate.hpp"

#include <Eigen/Eigenvalues>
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
  // Everything else has no command-line option: report the library's own message.
  try {
    validate(p);
    validate(options.analysis);
  } catch (const std::invalid_argument& e) {
    throw InputError("options", e.what());
  }
}

}  // namespace ugrasp::estimate
