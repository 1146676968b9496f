// A goodness-of-fit verdict on the best particle: are its kept residuals consistent with the
// noise model of Eq. (4), and does the cloud fit inside the object at all?
//
//  - χ² test: the statistic is the best particle's trimmed potential T = Σ_kept e_i (Eq. 6),
//    e_i = r_iᵀC⁻¹r_i. The residual to the closest visible model point keeps only the noise's
//    component across the surface (on a face, e_i ~ χ²₁; never more than |ε_i|²/σ² ~ χ²₃), and
//    the sum of the k smallest of m terms is at most the sum of any k of them, so under the
//    model with at most (1 − keep_fraction) outliers T is stochastically below χ² with
//    k·dof_per_point degrees of freedom. The fit fails when T exceeds that distribution's
//    upper quantile at `level` (Wilson & Hilferty's cube-root normal approximation, Proc. Natl.
//    Acad. Sci. 1931; at level 1e-3 it is 1.75 % above the exact quantile at 3 degrees of
//    freedom, < 0.5 % from 16 on: a slightly more lenient test, never a stricter one there).
//  - Extent: every kept point must lie within the object's bounding radius (about its
//    origin), plus `extent_sigmas` noise standard deviations, of the best pose's origin. A
//    cloud written in millimetres, or of a larger object, fails it.
//
// A failed verdict makes the estimate never ready to grasp (estimate.hpp).
// Thread-safety: pure functions. Lifetime: results own their data.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "ugrasp/core/pose.hpp"

namespace ugrasp::estimate {

struct FitTestOptions {
  /// Level α of the χ² test: the probability that a cloud that does follow the model fails
  /// it (at most, for dof_per_point >= the true per-point dof). Range (0, 0.5); default 1e-3.
  double level = 1e-3;
  /// Degrees of freedom per kept point. Range [1, 3]; default 1 (a point on a face: only the
  /// normal component of its noise is left in the residual; 3 is the bound that holds for
  /// every point, at the price of power).
  double dof_per_point = 1.0;
  /// Slack of the extent test in noise standard deviations. Range >= 0; default 4.
  double extent_sigmas = 4.0;
  /// Run the verdict at all. Default true.
  bool enabled = true;
};

struct FitVerdict {
  bool consistent = true;
  /// T, the best particle's trimmed potential; dof = k·dof_per_point; threshold the χ²
  /// quantile; p_value = P(χ²_dof ≥ T).
  double statistic = 0.0;
  double dof = 0.0;
  double threshold = 0.0;
  double p_value = 1.0;
  double level = 0.0;
  /// The largest distance of a kept point from the best pose's origin (m), and its limit.
  double extent = 0.0;
  double max_extent = 0.0;
  /// Empty when consistent, else what failed with the numbers.
  std::string reason;
};

/// Upper α quantile of χ² with `dof` degrees of freedom (Wilson–Hilferty), dof > 0.
double chi_squared_quantile_upper(double dof, double alpha);
/// P(χ²_dof ≥ x) (Wilson–Hilferty), dof > 0.
double chi_squared_survival(double x, double dof);

/// The verdict from the best pose's per-point potentials `e` (all points, cloud order), the
/// number that count (kept), the points, the object's bounding radius and the noise's largest
/// standard deviation.
FitVerdict fit_verdict(const Pose& best, const std::vector<double>& e, std::size_t kept,
                       const std::vector<Vec3>& points, double bounding_radius, double sigma_max,
                       const FitTestOptions& options);

/// Throws std::invalid_argument naming the first option out of range.
void validate(const FitTestOptions& options);

}  // namespace ugrasp::estimate
