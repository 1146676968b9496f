// The χ² and extent verdict (include/ugrasp/estimate/goodness_of_fit.hpp).
#include "ugrasp/estimate/goodness_of_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

namespace ugrasp::estimate {
namespace {

// Inverse of the standard normal upper tail: z with P(Z >= z) = p, by bisection on erfc.
double normal_upper_quantile(double p) {
  double lo = -40.0, hi = 40.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (0.5 * std::erfc(mid / std::sqrt(2.0)) > p)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

double chi_squared_quantile_upper(double dof, double alpha) {
  const double v = 2.0 / (9.0 * dof);
  const double c = 1.0 - v + normal_upper_quantile(alpha) * std::sqrt(v);
  return dof * std::max(c, 0.0) * std::max(c, 0.0) * std::max(c, 0.0);
}

double chi_squared_survival(double x, double dof) {
  if (!(x > 0.0)) return 1.0;
  const double v = 2.0 / (9.0 * dof);
  const double z = (std::cbrt(x / dof) - (1.0 - v)) / std::sqrt(v);
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

void validate(const FitTestOptions& o) {
  if (!(o.level > 0.0 && o.level < 0.5))
    throw std::invalid_argument("fit: level must be in (0, 0.5)");
  if (!(o.dof_per_point >= 1.0 && o.dof_per_point <= 3.0))
    throw std::invalid_argument("fit: dof_per_point must be in [1, 3]");
  if (!(o.extent_sigmas >= 0.0) || !std::isfinite(o.extent_sigmas))
    throw std::invalid_argument("fit: extent_sigmas must be >= 0");
}

FitVerdict fit_verdict(const Pose& best, const std::vector<double>& e, std::size_t kept,
                       const std::vector<Vec3>& points, double bounding_radius, double sigma_max,
                       const FitTestOptions& options) {
  FitVerdict v;
  v.level = options.level;
  if (!options.enabled || e.empty() || kept == 0) return v;
  std::vector<std::size_t> order(e.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  kept = std::min(kept, e.size());
  std::nth_element(
      order.begin(), order.begin() + static_cast<std::ptrdiff_t>(kept - 1), order.end(),
      [&](std::size_t a, std::size_t b) { return e[a] < e[b] || (e[a] == e[b] && a < b); });
  for (std::size_t j = 0; j < kept; ++j) {
    v.statistic += e[order[j]];
    v.extent = std::max(v.extent, (points[order[j]] - best.translation).norm());
  }
  v.dof = options.dof_per_point * static_cast<double>(kept);
  v.threshold = chi_squared_quantile_upper(v.dof, options.level);
  v.p_value = chi_squared_survival(v.statistic, v.dof);
  v.max_extent = bounding_radius + options.extent_sigmas * sigma_max;
  char buf[400];
  if (v.extent > v.max_extent) {
    std::snprintf(buf, sizeof buf,
                  "the kept points reach %.4g m from the best pose's origin, but the object "
                  "reaches %.4g m (bounding radius + %.3g sigma): wrong units or wrong object?",
                  v.extent, v.max_extent, options.extent_sigmas);
    v.reason = buf;
  }
  if (!(v.statistic <= v.threshold)) {
    std::snprintf(buf, sizeof buf,
                  "%sthe best pose's residuals are inconsistent with the noise model: chi2 = "
                  "%.4g over %.4g dof, above the %.3g-level threshold %.4g (p = %.2g)",
                  v.reason.empty() ? "" : "; ", v.statistic, v.dof, options.level, v.threshold,
                  v.p_value);
    v.reason += buf;
  }
  v.consistent = v.reason.empty();
  return v;
}

}  // namespace ugrasp::estimate
