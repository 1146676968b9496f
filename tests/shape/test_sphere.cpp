#include <gtest/gtest.h>

#include "ugrasp/shape/sphere.hpp"

using namespace ugrasp;

static_assert(Shape<Sphere>);

// Brute force over a dense, uniform sample of the visible surface.
TEST(Sphere, ClosestVisibleMatchesBruteForce) {
  const Sphere s(0.02);
  Rng rng(1);
  std::vector<SurfacePoint> dense(200000);
  for (auto& p : dense) p = s.sample_surface(rng);
  for (int k = 0; k < 200; ++k) {
    const Vec3 eye = rng.unit_vector() * rng.uniform(0.05, 1.0);
    const Vec3 q = rng.in_ball(0.06);
    const SurfacePoint got = s.closest_visible(q, eye);
    ASSERT_TRUE(got.found);
    EXPECT_NEAR(got.point.norm(), 0.02, 1e-12);
    EXPECT_GE(got.normal.dot(eye - got.point), -1e-12);
    double best = 1e9;
    for (const auto& p : dense)
      if (faces_viewpoint(p.point, p.normal, eye)) best = std::min(best, (p.point - q).norm());
    const double d = (got.point - q).norm();
    EXPECT_LE(d, best + 1e-12);
    EXPECT_GE(d, best - 5e-4);  // dense sample spacing ~ 0.2 mm
  }
}

TEST(Sphere, ViewpointInsideHasNoVisiblePoint) {
  const Sphere s(0.02);
  EXPECT_FALSE(s.closest_visible(Vec3(0.1, 0, 0), Vec3(0.01, 0, 0)).found);
}

TEST(Sphere, RejectsNonPositiveRadius) {
  EXPECT_THROW(Sphere(0.0), std::invalid_argument);
  EXPECT_THROW(Sphere(-1.0), std::invalid_argument);
  EXPECT_THROW(Sphere(std::nan("")), std::invalid_argument);
}
