// SE(3) δ-balls: uniform sampling in the geodesic rotation ball (Haar), in the axis cap, and the
// membership tests against the exact distances.
#include <gtest/gtest.h>

#include <cmath>

#include "ugrasp/estimate/pose_ball.hpp"

namespace ugrasp::estimate {
namespace {

// Uniform in the geodesic ball of radius r about a centre: P(angle <= x) = (x − sin x)/(r − sin r)
// (the Haar measure of SO(3) has angle density (1 − cos θ)/π). Ten equal-probability bins, a
// chi-square test at a fixed seed (9 degrees of freedom; 27.9 is the 0.1 % point).
TEST(PoseBall, RotationDrawsAreUniformInTheGeodesicBall) {
  const PoseBallMetric metric;
  Rng rng(17);
  const Quat centre(Eigen::AngleAxisd(1.1, Vec3(0.3, -0.5, 0.8).normalized()));
  for (double r : {0.05, 0.6, 2.0, 3.0}) {
    const int n = 20000, bins = 10;
    std::vector<int> count(bins, 0);
    const double total = r - std::sin(r);
    for (int i = 0; i < n; ++i) {
      const Quat q = metric.sample_rotation(centre, r, rng);
      const double a = rotation_angle(centre, q);
      ASSERT_LE(a, r + 1e-12);
      const double cdf = (a - std::sin(a)) / total;
      ++count[std::min(bins - 1, static_cast<int>(cdf * bins))];
    }
    double chi2 = 0.0;
    for (int c : count) chi2 += (c - n / bins) * (c - n / bins) / double(n / bins);
    EXPECT_LT(chi2, 27.9) << "radius " << r;
  }
  // Radius >= pi: all of SO(3) (Shoemake); the angle from any rotation then has the Haar law
  // P(angle <= x) = (x − sin x)/π.
  const int n = 20000;
  int below_half_pi = 0;
  for (int i = 0; i < n; ++i)
    below_half_pi += rotation_angle(centre, metric.sample_rotation(centre, kPi, rng)) <= 0.5 * kPi;
  EXPECT_NEAR(below_half_pi / double(n), (0.5 * kPi - 1.0) / kPi, 0.01);
}

// The axis-folded ball: the world direction of the axis is uniform on the cap of angular
// radius r (cos θ uniform in [cos r, 1]).
TEST(PoseBall, AxisDrawsAreUniformOnTheCap) {
  Symmetry sym;
  sym.axis = Vec3::UnitZ();
  sym.rotations.push_back(Quat(0, 1, 0, 0));
  const PoseBallMetric metric(sym, true);
  ASSERT_EQ(metric.fold(), RotationFold::kAxis);
  EXPECT_EQ(metric.rotation_dof(), 2);
  Rng rng(4);
  const Quat centre(Eigen::AngleAxisd(0.4, Vec3(1, 1, 0).normalized()));
  const Vec3 axis0 = centre * Vec3::UnitZ();
  for (double r : {0.1, 1.0, kPi}) {
    const int n = 20000;
    double mean_cos = 0.0;
    for (int i = 0; i < n; ++i) {
      const Quat q = metric.sample_rotation(centre, r, rng);
      const double c = (q * Vec3::UnitZ()).dot(axis0);
      ASSERT_GE(c, std::cos(r) - 1e-12);
      EXPECT_NEAR(metric.rotation_distance(centre, q), std::acos(std::min(1.0, c)), 1e-9);
      mean_cos += c / n;
    }
    EXPECT_NEAR(mean_cos, 0.5 * (1.0 + std::cos(r)), 0.01) << "radius " << r;
  }
}

TEST(PoseBall, IsotropicFoldDropsRotation) {
  Symmetry sym;
  sym.isotropic = true;
  const PoseBallMetric metric(sym, true);
  EXPECT_EQ(metric.rotation_dof(), 0);
  Rng rng(1);
  const Quat q = metric.sample_rotation(Quat(Eigen::AngleAxisd(1.0, Vec3::UnitX())), 0.5, rng);
  EXPECT_EQ(q.coeffs(), Quat::Identity().coeffs());
  EXPECT_EQ(metric.rotation_distance(rng.rotation(), rng.rotation()), 0.0);
  // Without folding the sphere metric is the plain SO(3) one.
  EXPECT_EQ(PoseBallMetric(sym, false).fold(), RotationFold::kNone);
}

TEST(PoseBall, TranslationDrawsAreUniformInTheBall) {
  Rng rng(9);
  const double r = 0.02;
  const int n = 40000;
  int inner = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 v = PoseBallMetric::uniform_in_ball(rng, r);
    ASSERT_LE(v.norm(), r);
    inner += v.norm() <= 0.5 * r;
  }
  EXPECT_NEAR(inner / double(n), 0.125, 0.006);  // (1/2)^3 of the volume
}

// close(key(a), key(b), cos_threshold(r)) is exactly dist(a, b) <= r.
TEST(PoseBall, MembershipMatchesTheDistance) {
  Symmetry axis_sym;
  axis_sym.axis = Vec3::UnitZ();
  for (const PoseBallMetric& metric : {PoseBallMetric(), PoseBallMetric(axis_sym, true)}) {
    Rng rng(23);
    for (int i = 0; i < 5000; ++i) {
      const Quat a = rng.rotation();
      const Quat b = metric.sample_rotation(a, rng.uniform(0.0, 1.5), rng);
      const double r = rng.uniform(0.0, 1.5);
      const double d = metric.rotation_distance(a, b);
      if (std::abs(d - r) < 1e-9) continue;
      EXPECT_EQ(metric.close(metric.key(a), metric.key(b), metric.cos_threshold(r)), d <= r);
    }
    // Radii of pi or more contain everything.
    EXPECT_TRUE(metric.close(metric.key(Quat::Identity()), metric.key(Quat(0, 1, 0, 0)),
                             metric.cos_threshold(4.0)));
  }
}

}  // namespace
}  // namespace ugrasp::estimate
