// Triangulation and the epipolar geometry on synthetic projections through OpenCV's distortion
// model (written out here from its documented formula, independent of the library): points are
// recovered to 1e-9 m, F maps them to their epipolar lines, and the depth and reprojection
// tests reject exactly the points they should.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "ugrasp/core/error.hpp"
#include "ugrasp/vision/calibration.hpp"
#include "ugrasp/vision/triangulation.hpp"

namespace ugrasp::vision {
namespace {

StereoCalibration camera_pair() {
  StereoCalibration c;
  c.M1 << 535.0, 0, 342.0, 0, 533.0, 234.0, 0, 0, 1;
  c.D1.resize(5);
  c.D1 << -0.28, 0.09, 0.001, -0.0003, -0.01;
  c.M2 << 538.0, 0, 327.0, 0, 537.0, 249.0, 0, 0, 1;
  c.D2.resize(5);
  c.D2 << -0.27, 0.08, -0.0008, 0.0005, 0.0;
  c.R = Eigen::AngleAxisd(0.01, Vec3(0.2, 1.0, 0.1).normalized()).toRotationMatrix();
  c.T = Vec3(-0.0836, 0.0008, -0.0005);
  c.image_width = 640;
  c.image_height = 480;
  return c;
}

// OpenCV's model (k1, k2, p1, p2, k3) for a point in the camera frame.
Vec2 project(const Mat3& M, const Eigen::VectorXd& D, const Vec3& X) {
  const double x = X.x() / X.z(), y = X.y() / X.z(), r2 = x * x + y * y;
  const double radial = 1 + D(0) * r2 + D(1) * r2 * r2 + D(4) * r2 * r2 * r2;
  const double xd = x * radial + 2 * D(2) * x * y + D(3) * (r2 + 2 * x * x);
  const double yd = y * radial + D(2) * (r2 + 2 * y * y) + 2 * D(3) * x * y;
  return {M(0, 0) * xd + M(0, 1) * yd + M(0, 2), M(1, 1) * yd + M(1, 2)};
}

std::vector<Vec3> scene_points(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) p.emplace_back(0.15 * u(rng), 0.1 * u(rng), 0.5 + 0.2 * u(rng));
  return p;
}

TEST(Triangulation, RecoversPointsThroughDistortion) {
  const StereoCalibration c = camera_pair();
  const std::vector<Vec3> truth = scene_points(200, 1);
  std::vector<Vec2> l, r;
  for (const Vec3& X : truth) {
    l.push_back(project(c.M1, c.D1, X));
    r.push_back(project(c.M2, c.D2, c.R * X + c.T));
  }
  const Triangulation t = triangulate(c, l, r);
  ASSERT_EQ(t.points.size(), truth.size());
  double worst = 0, worst_err = 0;
  for (std::size_t k = 0; k < t.points.size(); ++k) {
    EXPECT_EQ(t.index[k], k);
    worst = std::max(worst, (t.points[k] - truth[k]).norm());
    worst_err = std::max(worst_err, t.reprojection_error[k]);
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_err, 1e-6);

  // Undistorted pixels satisfy x_rᵀ F x_l = 0 (as a distance to the line, px).
  const Mat3 F = fundamental_matrix(c);
  const std::vector<Vec2> ul = undistort_pixels(c, Camera::kLeft, l);
  const std::vector<Vec2> ur = undistort_pixels(c, Camera::kRight, r);
  double worst_line = 0;
  for (std::size_t k = 0; k < ul.size(); ++k) {
    const Vec3 line = F * ul[k].homogeneous();
    worst_line =
        std::max(worst_line, std::abs(line.dot(ur[k].homogeneous())) / line.head<2>().norm());
  }
  EXPECT_LT(worst_line, 1e-6);
  // Mutation: the distorted pixels are off their lines by pixels, so the test can fail.
  const Vec2 corner = project(c.M1, c.D1, Vec3(0.15, 0.1, 0.4));
  const Vec2 corner_r = project(c.M2, c.D2, c.R * Vec3(0.15, 0.1, 0.4) + c.T);
  const Vec3 line_c = F * corner.homogeneous();
  EXPECT_GT(std::abs(line_c.dot(corner_r.homogeneous())) / line_c.head<2>().norm(), 0.5);
}

TEST(Triangulation, RejectsBehindAndInconsistentPairs) {
  const StereoCalibration c = camera_pair();
  std::vector<Vec3> truth = scene_points(20, 2);
  std::vector<Vec2> l, r;
  for (const Vec3& X : truth) {
    l.push_back(project(c.M1, c.D1, X));
    r.push_back(project(c.M2, c.D2, c.R * X + c.T));
  }
  // Pair 3: a point behind both cameras (its pixels are those of -X, which project the same
  // through a pinhole, so the linear solution is the point behind).
  {
    const Vec3 X = truth[3];
    l[3] = c.M1.col(2).head<2>() + Vec2(c.M1(0, 0) * X.x() / X.z(), c.M1(1, 1) * X.y() / X.z());
    const Vec3 Xb = -X;
    const Vec3 Xr = c.R * Xb + c.T;
    r[3] = (c.M2 * Xr).hnormalized();
    // Undistorted pixels in, so the model has no distortion to undo here.
    std::vector<Vec2> ul = undistort_pixels(c, Camera::kLeft, l);
    std::vector<Vec2> ur = undistort_pixels(c, Camera::kRight, r);
    ul[3] = (c.M1 * Xb).hnormalized();
    ur[3] = (c.M2 * Xr).hnormalized();
    // Pair 7: 3 px off in the right image along the epipolar line's normal (vertical here).
    ur[7].y() += 3.0;
    const Triangulation t = triangulate_undistorted(c, ul, ur);
    EXPECT_EQ(t.rejected_depth, 1u);
    EXPECT_EQ(t.rejected_reprojection, 1u);
    ASSERT_EQ(t.points.size(), 18u);
    for (std::size_t k = 0; k < t.points.size(); ++k) {
      EXPECT_NE(t.index[k], 3u);
      EXPECT_NE(t.index[k], 7u);
    }
    // With a looser threshold the 3 px pair is kept, with an error of about half of it.
    TriangulationOptions loose;
    loose.max_reprojection_error = 5;
    const Triangulation t2 = triangulate_undistorted(c, ul, ur, loose);
    ASSERT_EQ(t2.points.size(), 19u);
    const auto it = std::find(t2.index.begin(), t2.index.end(), 7u);
    ASSERT_NE(it, t2.index.end());
    const double e7 = t2.reprojection_error[static_cast<std::size_t>(it - t2.index.begin())];
    EXPECT_GT(e7, 1.0);
    EXPECT_LT(e7, 2.0);
    // max_depth cuts the far points.
    TriangulationOptions near;
    near.max_depth = 0.5;
    std::size_t far = 0;
    for (std::size_t k = 0; k < truth.size(); ++k)
      if (k != 3 && k != 7 && truth[k].z() > 0.5) ++far;
    const Triangulation t3 = triangulate_undistorted(c, ul, ur, near);
    EXPECT_EQ(t3.rejected_depth, 1u + far);
    EXPECT_GT(far, 0u);
  }
  EXPECT_THROW(triangulate(c, l, {r.begin(), r.end() - 1}), InputError);
  TriangulationOptions bad;
  bad.max_reprojection_error = 0;
  EXPECT_THROW(triangulate(c, l, r, bad), InputError);
}

}  // namespace
}  // namespace ugrasp::vision
