// Symmetry groups map the surface onto itself; errors modulo symmetry against brute force.
#include <gtest/gtest.h>

#include "ugrasp/shape/any_shape.hpp"
#include "ugrasp/shape/symmetry.hpp"

using namespace ugrasp;

namespace {

Quat rot_z(double phi) { return Quat(Eigen::AngleAxisd(phi, Vec3::UnitZ())); }

template <class S>
void expect_maps_surface_to_surface(const S& shape, int samples, std::uint64_t seed) {
  Rng rng(seed);
  const Symmetry& sym = shape.symmetry();
  for (int i = 0; i < samples; ++i) {
    const SurfacePoint p = shape.sample_surface(rng);
    std::vector<Quat> elements = sym.rotations;
    if (sym.axis) {
      for (const Quat& s : sym.rotations)
        elements.push_back(Quat(Eigen::AngleAxisd(rng.uniform(0, 2 * kPi), *sym.axis)) * s);
    }
    if (sym.isotropic) elements.push_back(rng.rotation());
    for (const Quat& s : elements) {
      const Vec3 x = s * p.point, n = s * p.normal;
      const SurfacePoint c = shape.closest(x);
      ASSERT_LT((c.point - x).norm(), 1e-12) << describe(AnyShape(shape));
      // Where the normal is unique (away from edges), it maps onto the normal there.
      if ((c.normal - n).norm() > 1e-9) {
        const SurfacePoint back = shape.closest(x + 1e-4 * n);
        EXPECT_LT((back.point - x).norm(), 1e-12);
      }
    }
  }
}

}  // namespace

TEST(Symmetry, BoxGroupSizes) {
  EXPECT_EQ(Box(1, 2, 3).symmetry().rotations.size(), 4u);
  EXPECT_EQ(Box(1, 1, 3).symmetry().rotations.size(), 8u);
  EXPECT_EQ(Box(2, 1, 2).symmetry().rotations.size(), 8u);
  EXPECT_EQ(Box(1, 1, 1).symmetry().rotations.size(), 24u);
  EXPECT_TRUE(Box(1, 2, 3).symmetry().rotations[0].isApprox(Quat::Identity()));
}

TEST(Symmetry, BoxGroupIsAGroupOfDistinctElements) {
  for (const Box& b : {Box(1, 2, 3), Box(1, 1, 3), Box(3, 1, 3), Box(1, 1, 1)}) {
    const auto& g = b.symmetry().rotations;
    for (size_t i = 0; i < g.size(); ++i) {
      for (size_t j = 0; j < g.size(); ++j) {
        if (i != j) {
          EXPECT_GT(rotation_angle(g[i], g[j]), 0.1);
        }
        const Quat prod = g[i] * g[j];  // closure
        double nearest = 10;
        for (const Quat& k : g) nearest = std::min(nearest, rotation_angle(prod, k));
        EXPECT_LT(nearest, 1e-9);
      }
    }
  }
}

TEST(Symmetry, MapsSurfacePointsToSurfacePoints) {
  expect_maps_surface_to_surface(Box(0.02, 0.03, 0.05), 2000, 1);
  expect_maps_surface_to_surface(Box(0.02, 0.02, 0.05), 2000, 2);
  expect_maps_surface_to_surface(Box(0.03, 0.03, 0.03), 500, 3);
  expect_maps_surface_to_surface(Cylinder(0.01, 0.08), 2000, 4);
  expect_maps_surface_to_surface(Sphere(0.02), 2000, 5);
}

TEST(Symmetry, NonSymmetriesMoveTheSurface) {
  // A quarter turn is not a symmetry of a box with distinct sides: some corner leaves the surface.
  const Box b(0.02, 0.03, 0.05);
  const Quat q = rot_z(kPi / 2);
  const Vec3 corner = b.half_extents();
  EXPECT_GT((b.closest(q * corner).point - q * corner).norm(), 1e-3);
  const Cylinder c(0.01, 0.08);
  const Quat tilt(Eigen::AngleAxisd(kPi / 2, Vec3::UnitX()));
  const Vec3 top(0, 0, 0.04);
  EXPECT_GT((c.closest(tilt * top).point - tilt * top).norm(), 1e-3);
}

TEST(Symmetry, ErrorIsZeroForEquivalentRotations) {
  Rng rng(9);
  const Box b(0.02, 0.03, 0.05);
  const Cylinder c(0.01, 0.08);
  for (int i = 0; i < 500; ++i) {
    const Quat a = rng.rotation();
    for (const Quat& s : b.symmetry().rotations)
      EXPECT_LT(rotation_error_modulo_symmetry(a, a * s, b.symmetry()), 1e-6);
    for (const Quat& s : c.symmetry().rotations)
      EXPECT_LT(rotation_error_modulo_symmetry(a, a * s * rot_z(rng.uniform(-4, 4)), c.symmetry()),
                1e-6);
    EXPECT_EQ(rotation_error_modulo_symmetry(a, rng.rotation(), Sphere(1).symmetry()), 0.0);
  }
}

TEST(Symmetry, ErrorMatchesBruteForceOverTheGroup) {
  Rng rng(10);
  const Box b(0.02, 0.02, 0.05);
  const Cylinder c(0.01, 0.08);
  Symmetry axis_only;  // continuous z, no flip
  axis_only.axis = Vec3::UnitZ();
  for (int i = 0; i < 300; ++i) {
    const Quat a = rng.rotation(), q = rng.rotation();
    double brute = 10;
    for (const Quat& s : b.symmetry().rotations) brute = std::min(brute, rotation_angle(a, q * s));
    EXPECT_NEAR(rotation_error_modulo_symmetry(a, q, b.symmetry()), brute, 1e-9);

    // Continuous axis: dense phi grid (step 0.001 rad -> error within 5e-4 rad of the minimum).
    double brute_c = 10, brute_axis = 10;
    for (const Quat& s : c.symmetry().rotations) {
      for (int k = 0; k < 6284; ++k) {
        const double e = rotation_angle(a, q * s * rot_z(k * 1e-3));
        brute_c = std::min(brute_c, e);
        if (s.isApprox(Quat::Identity())) brute_axis = std::min(brute_axis, e);
      }
    }
    const double got = rotation_error_modulo_symmetry(a, q, c.symmetry());
    EXPECT_LE(got, brute_c + 1e-12);
    EXPECT_GE(got, brute_c - 5e-4);
    // About an axis alone, the error is the angle between the world axes a z and q z.
    const double axis_angle =
        std::acos(std::clamp((a * Vec3::UnitZ()).dot(q * Vec3::UnitZ()), -1.0, 1.0));
    EXPECT_NEAR(rotation_error_modulo_symmetry(a, q, axis_only), axis_angle, 1e-7);
    EXPECT_GE(rotation_error_modulo_symmetry(a, q, axis_only), brute_axis - 5e-4);
  }
  // No symmetry: the plain geodesic angle.
  const Quat a = rng.rotation(), q = rng.rotation();
  EXPECT_NEAR(rotation_error_modulo_symmetry(a, q, Symmetry{}), rotation_angle(a, q), 1e-12);
}

TEST(Symmetry, ClosestSymmetricRotationIsEquivalentAndClosest) {
  Rng rng(11);
  const Box cube(0.03, 0.03, 0.03);
  const Cylinder c(0.01, 0.08);
  for (const Symmetry* sym : {&cube.symmetry(), &c.symmetry()}) {
    for (int i = 0; i < 300; ++i) {
      const Quat ref = rng.rotation(), q = rng.rotation();
      const Quat folded = closest_symmetric_rotation(ref, q, *sym);
      EXPECT_GE(folded.dot(ref), 0.0);
      EXPECT_NEAR(folded.norm(), 1.0, 1e-12);
      EXPECT_LT(rotation_error_modulo_symmetry(folded, q, *sym), 1e-6);  // same class
      EXPECT_NEAR(rotation_angle(ref, folded), rotation_error_modulo_symmetry(ref, q, *sym), 1e-7);
    }
  }
  const Quat r = rng.rotation();
  EXPECT_TRUE(closest_symmetric_rotation(r, rng.rotation(), Sphere(1).symmetry()).isApprox(r));
}

TEST(Symmetry, SymmetricPosesPlaceTheSameSurface) {
  const Box b(0.02, 0.03, 0.05);
  Rng rng(12);
  const Pose pose(rng.rotation(), Vec3(0.1, -0.2, 0.3));
  const auto poses = symmetric_poses(pose, b.symmetry());
  ASSERT_EQ(poses.size(), 4u);
  EXPECT_TRUE(poses[0].rotation.isApprox(pose.rotation));
  for (const Pose& p : poses) {
    for (int i = 0; i < 100; ++i) {
      const Vec3 world = p * b.sample_surface(rng).point;
      const Vec3 local = pose.inverse_apply(world);
      EXPECT_LT((b.closest(local).point - local).norm(), 1e-12);
    }
  }
}
