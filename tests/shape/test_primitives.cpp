// Box and Cylinder: exact queries against brute force on dense surface grids, visibility from many
// viewpoints, uniform sampling, bounds, and bad dimensions.
#include <gtest/gtest.h>

#include <array>

#include "shape/primitive_grids.hpp"
#include "ugrasp/shape/any_shape.hpp"

using namespace ugrasp;
using ugrasp::test::SurfaceGrid;

static_assert(Shape<Box>);
static_assert(Shape<Cylinder>);
static_assert(Shape<Sphere>);

namespace {

struct Brute {
  double all = 1e300, visible = 1e300;
};

Brute brute_force(const SurfaceGrid& g, const Vec3& q, const Vec3& eye) {
  Brute b;
  for (const auto& p : g.points) {
    const double d = (p.point - q).squaredNorm();
    b.all = std::min(b.all, d);
    if (faces_viewpoint(p.point, p.normal, eye)) b.visible = std::min(b.visible, d);
  }
  b.all = std::sqrt(b.all);
  b.visible = std::sqrt(b.visible);
  return b;
}

// Queries and viewpoints around a shape of bounding radius R: queries from inside to 2R out
// (most near the surface, as the likelihood asks), viewpoints from just outside to far away.
Vec3 random_query(Rng& rng, double R) {
  return rng.uniform() < 0.5 ? rng.in_ball(2.0 * R) : rng.unit_vector() * rng.uniform(0.5, 1.3) * R;
}
Vec3 random_eye(Rng& rng, double R) { return rng.unit_vector() * R * std::exp(rng.uniform(0, 4)); }

template <class S>
double surface_residual(const S& s, const Vec3& x);

template <>
double surface_residual(const Sphere& s, const Vec3& x) {
  return std::abs(x.norm() - s.radius());
}
template <>
double surface_residual(const Box& b, const Vec3& x) {
  const Vec3 e = x.cwiseAbs() - b.half_extents();
  return std::max(std::abs(e.maxCoeff()), std::max(0.0, e.maxCoeff()));
}
template <>
double surface_residual(const Cylinder& c, const Vec3& x) {
  const double er = std::hypot(x.x(), x.y()) - c.radius(), ez = std::abs(x.z()) - 0.5 * c.height();
  if (er > 1e-12 || ez > 1e-12) return std::max(er, ez);
  return std::abs(std::max(er, ez));
}

template <class S>
void check_against_grid(const S& shape, const SurfaceGrid& grid, std::uint64_t seed, int queries) {
  Rng rng(seed);
  const double R = shape.bounding_radius();
  const double tol = 2.0 * grid.covering_radius;
  int visible_found = 0;
  for (int k = 0; k < queries; ++k) {
    const Vec3 q = random_query(rng, R);
    const Vec3 eye = random_eye(rng, R);
    const Brute b = brute_force(grid, q, eye);
    const SurfacePoint c = shape.closest(q);
    ASSERT_TRUE(c.found);
    EXPECT_LT(surface_residual(shape, c.point), 1e-12);
    EXPECT_NEAR(c.normal.norm(), 1.0, 1e-12);
    const double dc = (c.point - q).norm();
    EXPECT_LE(dc, b.all + 1e-12) << "q " << q.transpose();
    EXPECT_GE(dc, b.all - tol) << "q " << q.transpose();

    const SurfacePoint v = shape.closest_visible(q, eye);
    ASSERT_EQ(v.found, b.visible < 1e299) << "eye " << eye.transpose();
    if (!v.found) continue;
    ++visible_found;
    EXPECT_LT(surface_residual(shape, v.point), 1e-12);
    EXPECT_NEAR(v.normal.norm(), 1.0, 1e-12);
    // The normal faces the viewpoint (>= 0 up to rounding: the boundary of the visible set
    // counts as visible).
    EXPECT_GE(v.normal.dot(eye - v.point), -1e-12) << "eye " << eye.transpose();
    const double dv = (v.point - q).norm();
    EXPECT_LE(dv, b.visible + 1e-12) << "q " << q.transpose() << " eye " << eye.transpose();
    EXPECT_GE(dv, b.visible - tol) << "q " << q.transpose() << " eye " << eye.transpose();
    EXPECT_GE(dv, dc - 1e-12);  // restricting to the visible part never gets closer
  }
  EXPECT_GT(visible_found, queries * 9 / 10);
}

}  // namespace

TEST(Sphere, ClosestAndClosestVisibleMatchBruteForceGrid) {
  const Sphere s(0.02);
  const SurfaceGrid g = ugrasp::test::sphere_grid(s, 250, 500);
  ASSERT_LT(g.covering_radius, 0.0005);
  check_against_grid(s, g, 10, 2000);
}

TEST(Box, ClosestAndClosestVisibleMatchBruteForce) {
  const Box b(0.055, 0.035, 0.085);
  const SurfaceGrid g = ugrasp::test::box_grid(b, 120);
  ASSERT_LT(g.covering_radius, 0.0005);
  check_against_grid(b, g, 11, 2000);
}

TEST(Cylinder, ClosestAndClosestVisibleMatchBruteForce) {
  const Cylinder c(0.011, 0.09);
  const SurfaceGrid g = ugrasp::test::cylinder_grid(c, 360, 300, 40);
  ASSERT_LT(g.covering_radius, 0.0005);
  check_against_grid(c, g, 12, 2000);
}

TEST(Cylinder, FlatDiscAndLongRodMatchBruteForce) {
  const Cylinder disc(0.05, 0.004), rod(0.003, 0.2);
  check_against_grid(disc, ugrasp::test::cylinder_grid(disc, 720, 8, 100), 13, 500);
  check_against_grid(rod, ugrasp::test::cylinder_grid(rod, 60, 800, 6), 14, 500);
}

TEST(Box, KnownAnswers) {
  const Box b(2, 4, 6);
  // Outside, facing +x: clamp.
  auto p = b.closest_visible(Vec3(3, 0.5, 0.5), Vec3(10, 0, 0));
  EXPECT_TRUE(p.point.isApprox(Vec3(1, 0.5, 0.5)));
  EXPECT_TRUE(p.normal.isApprox(Vec3(1, 0, 0)));
  // A point behind the box seen from +x: the closest visible point is on the +x face.
  p = b.closest_visible(Vec3(-3, 0.5, 0.5), Vec3(10, 0, 0));
  EXPECT_TRUE(p.point.isApprox(Vec3(1, 0.5, 0.5)));
  // Same point from a corner view (+x, +y, +z faces visible): the +y face is nearer.
  p = b.closest_visible(Vec3(-3, 1.5, 0.5), Vec3(10, 10, 10));
  EXPECT_TRUE(p.point.isApprox(Vec3(-1, 2, 0.5)));
  EXPECT_TRUE(p.normal.isApprox(Vec3(0, 1, 0)));
  // Inside: nearest face.
  p = b.closest(Vec3(0.1, 0.2, 2.9));
  EXPECT_TRUE(p.point.isApprox(Vec3(0.1, 0.2, 3)));
  EXPECT_TRUE(p.normal.isApprox(Vec3(0, 0, 1)));
  // Viewpoint inside: nothing visible.
  EXPECT_FALSE(b.closest_visible(Vec3(5, 5, 5), Vec3(0.5, 0.5, 0.5)).found);
}

TEST(Cylinder, KnownAnswers) {
  const Cylinder c(1.0, 2.0);
  // Seen from +x far away, the visible side arc is about +-acos(1/100) around +x; a query at -x
  // (behind) maps to the arc's end nearest to it; the y sign picks the end.
  const Vec3 eye(100, 0, 0);
  auto p = c.closest_visible(Vec3(-2, 0.1, 0.3), eye);
  const double a = std::acos(1.0 / 100.0);
  EXPECT_NEAR(p.point.x(), std::cos(a), 1e-12);
  EXPECT_NEAR(p.point.y(), std::sin(a), 1e-12);
  EXPECT_NEAR(p.point.z(), 0.3, 1e-12);
  EXPECT_NEAR(p.normal.dot(eye - p.point), 0.0, 1e-9);  // on the visibility boundary
  // From above, the top cap wins for a point above the axis.
  p = c.closest_visible(Vec3(0.2, 0.1, 0.5), Vec3(0.5, 0, 10));
  EXPECT_TRUE(p.point.isApprox(Vec3(0.2, 0.1, 1)));
  EXPECT_TRUE(p.normal.isApprox(Vec3(0, 0, 1)));
  // Inside, nearer the side than the caps.
  p = c.closest(Vec3(0.9, 0, 0.1));
  EXPECT_TRUE(p.point.isApprox(Vec3(1, 0, 0.1)));
  // Inside the solid or in its end slabs without seeing a cap: nothing visible.
  EXPECT_FALSE(c.closest_visible(Vec3(5, 0, 0), Vec3(0.5, 0, 0.5)).found);
  // Above the top cap but within the radius: only the cap.
  p = c.closest_visible(Vec3(5, 0, 0), Vec3(0.5, 0, 1.5));
  EXPECT_TRUE(p.point.isApprox(Vec3(1, 0, 1)));
  EXPECT_TRUE(p.normal.isApprox(Vec3(0, 0, 1)));
}

TEST(Primitives, ViewpointsAllAroundConvexVisibility) {
  // From many viewpoints on a sphere around each shape, every closest-visible answer faces the
  // viewpoint and the segment from it to the viewpoint leaves the solid at once (convex shapes:
  // the point is really seen).
  const Box b(0.03, 0.05, 0.02);
  const Cylinder c(0.02, 0.07);
  Rng rng(21);
  for (int k = 0; k < 3000; ++k) {
    const Vec3 eye = rng.unit_vector() * rng.uniform(0.06, 2.0);
    const Vec3 q = rng.in_ball(0.08);
    for (const SurfacePoint& p : {b.closest_visible(q, eye), c.closest_visible(q, eye)}) {
      ASSERT_TRUE(p.found);
      EXPECT_GE(p.normal.dot(eye - p.point), -1e-12);
    }
    const SurfacePoint pb = b.closest_visible(q, eye);
    const Vec3 mid = pb.point + 1e-6 * (eye - pb.point).normalized();
    EXPECT_GT((mid.cwiseAbs() - b.half_extents()).maxCoeff(), -1e-9);  // not inside
  }
}

TEST(Primitives, SamplingIsUniformByArea) {
  // Per-face counts of a box within 4 binomial standard deviations of area * N / total.
  const Box b(0.01, 0.02, 0.05);
  Rng rng(5);
  const int n = 200000;
  std::array<int, 6> count{};
  for (int i = 0; i < n; ++i) {
    const SurfacePoint p = b.sample_surface(rng);
    int axis = 0;
    for (int a = 0; a < 3; ++a)
      if (std::abs(p.normal[a]) > 0.5) axis = a;
    ++count[2 * axis + (p.normal[axis] > 0 ? 0 : 1)];
    ASSERT_NEAR(std::abs(p.point[axis]), b.half_extents()[axis], 1e-15);
  }
  const Vec3 s = b.sides();
  const std::array<double, 3> face_area{s.y() * s.z(), s.x() * s.z(), s.x() * s.y()};
  for (int f = 0; f < 6; ++f) {
    const double pr = face_area[f / 2] / b.area();
    EXPECT_NEAR(count[f], n * pr, 4.0 * std::sqrt(n * pr * (1 - pr))) << "face " << f;
  }
  // Within a face, uniform: on the +x face, y has mean 0 and variance sy^2 / 12.
  double sum = 0, sum2 = 0;
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const SurfacePoint p = b.sample_surface(rng);
    if (p.normal.x() < 0.5) continue;
    sum += p.point.y(), sum2 += p.point.y() * p.point.y(), ++m;
  }
  const double var = s.y() * s.y() / 12.0;
  EXPECT_NEAR(sum / m, 0.0, 4.0 * std::sqrt(var / m));
  EXPECT_NEAR(sum2 / m, var, 4.0 * std::sqrt(var * var * 0.8 / m));  // Var(y^2) = 4/5 var^2
  // Cylinder: side / caps ratio, and radial uniformity on the caps (P(rad < r/2) = 1/4).
  const Cylinder c(0.02, 0.03);
  int side = 0, top = 0, inner = 0, caps = 0;
  for (int i = 0; i < n; ++i) {
    const SurfacePoint p = c.sample_surface(rng);
    if (std::abs(p.normal.z()) < 0.5) {
      ++side;
      ASSERT_NEAR(std::hypot(p.point.x(), p.point.y()), 0.02, 1e-15);
    } else {
      ++caps;
      if (p.normal.z() > 0) ++top;
      if (std::hypot(p.point.x(), p.point.y()) < 0.01) ++inner;
    }
  }
  const double ps = 2 * kPi * 0.02 * 0.03 / c.area();
  EXPECT_NEAR(side, n * ps, 4.0 * std::sqrt(n * ps * (1 - ps)));
  EXPECT_NEAR(top, caps * 0.5, 4.0 * std::sqrt(caps * 0.25));
  EXPECT_NEAR(inner, caps * 0.25, 4.0 * std::sqrt(caps * 0.25 * 0.75));
}

TEST(Primitives, SampleVisibleOnlyReturnsVisiblePoints) {
  const Cylinder c(0.02, 0.03);
  Rng rng(8);
  const Vec3 eye(0.3, 0.1, 0.2);
  for (int i = 0; i < 1000; ++i) {
    const SurfacePoint p = sample_visible(c, eye, rng);
    ASSERT_TRUE(p.found);
    EXPECT_GT(p.normal.dot(eye - p.point), 0.0);
  }
  EXPECT_FALSE(sample_visible(c, Vec3(0, 0, 0), rng, 100).found);
}

TEST(Primitives, BoundsAndAreas) {
  const Box b(0.02, 0.04, 0.06);
  EXPECT_NEAR(b.area(), 2 * (0.02 * 0.04 + 0.02 * 0.06 + 0.04 * 0.06), 1e-15);
  EXPECT_NEAR(b.bounding_radius(), 0.5 * std::sqrt(0.02 * 0.02 + 0.04 * 0.04 + 0.06 * 0.06), 1e-15);
  EXPECT_TRUE(b.bounding_box().max().isApprox(Vec3(0.01, 0.02, 0.03)));
  const Cylinder c(0.01, 0.08);
  EXPECT_NEAR(c.area(), 2 * kPi * 0.01 * 0.08 + 2 * kPi * 1e-4, 1e-15);
  EXPECT_NEAR(c.bounding_radius(), std::hypot(0.01, 0.04), 1e-15);
  EXPECT_TRUE(c.bounding_box().min().isApprox(Vec3(-0.01, -0.01, -0.04)));
  // Every sampled point lies within both bounds.
  Rng rng(3);
  for (int i = 0; i < 10000; ++i) {
    const Vec3 pb = b.sample_surface(rng).point, pc = c.sample_surface(rng).point;
    EXPECT_LE(pb.norm(), b.bounding_radius() + 1e-15);
    EXPECT_LE(pc.norm(), c.bounding_radius() + 1e-15);
  }
}

TEST(Primitives, RejectBadDimensionsNamingTheField) {
  auto message = [](auto&& make) {
    try {
      make();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  const double nan = std::nan(""), inf = INFINITY;
  EXPECT_NE(message([] { Box(0.0, 1, 1); }).find("sx"), std::string::npos);
  EXPECT_NE(message([] { Box(1, -1, 1); }).find("sy"), std::string::npos);
  EXPECT_NE(message([&] { Box(1, 1, nan); }).find("sz"), std::string::npos);
  EXPECT_NE(message([&] { Box(1, inf, 1); }).find("sy"), std::string::npos);
  EXPECT_NE(message([] { Cylinder(0.0, 1); }).find("radius"), std::string::npos);
  EXPECT_NE(message([&] { Cylinder(1, nan); }).find("height"), std::string::npos);
  EXPECT_NE(message([&] { Cylinder(inf, 1); }).find("radius"), std::string::npos);
  EXPECT_NE(message([] { Cylinder(1, -2); }).find("height"), std::string::npos);
}

TEST(AnyShape, KindAndDescription) {
  const AnyShape b = Box(0.055, 0.035, 0.085), c = Cylinder(0.011, 0.09), s = Sphere(0.02);
  EXPECT_EQ(kind_name(b), "box");
  EXPECT_EQ(kind_name(c), "cylinder");
  EXPECT_EQ(kind_name(s), "sphere");
  EXPECT_EQ(describe(b), "box:0.055,0.035,0.085");
  EXPECT_EQ(describe(c), "cylinder:0.011,0.09");
  EXPECT_EQ(describe(s), "sphere:0.02");
  EXPECT_EQ(symmetry_of(b).rotations.size(), 4u);
  EXPECT_TRUE(symmetry_of(c).axis.has_value());
  EXPECT_TRUE(symmetry_of(s).isotropic);
}
