// Linear (DLT) triangulation in normalised coordinates, with depth and reprojection tests.
#include "ugrasp/vision/triangulation.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "ugrasp/core/error.hpp"

namespace ugrasp::vision {
namespace {

void check_options(const TriangulationOptions& o) {
  if (!(o.max_reprojection_error > 0))
    throw InputError("triangulate", "max_reprojection_error must be > 0 px");
  if (!(o.min_depth >= 0) || !std::isfinite(o.min_depth))
    throw InputError("triangulate", "min_depth must be a finite depth >= 0 m");
  if (!(o.max_depth > o.min_depth))
    throw InputError("triangulate", "max_depth must be > min_depth");
}

}  // namespace

Triangulation triangulate_undistorted(const StereoCalibration& c, const std::vector<Vec2>& left,
                                      const std::vector<Vec2>& right,
                                      const TriangulationOptions& o) {
  if (left.size() != right.size())
    throw InputError("triangulate", std::to_string(left.size()) + " left pixels but " +
                                        std::to_string(right.size()) + " right pixels");
  check_options(o);
  const Mat3 K1i = c.M1.inverse(), K2i = c.M2.inverse();
  Eigen::Matrix<double, 3, 4> P1 = Eigen::Matrix<double, 3, 4>::Zero(), P2;
  P1.leftCols<3>().setIdentity();
  P2.leftCols<3>() = c.R;
  P2.col(3) = c.T;
  Triangulation out;
  for (std::size_t i = 0; i < left.size(); ++i) {
    const Vec3 a = K1i * left[i].homogeneous(), b = K2i * right[i].homogeneous();
    const Vec2 xl = a.hnormalized(), xr = b.hnormalized();
    Eigen::Matrix4d A;
    A.row(0) = xl.x() * P1.row(2) - P1.row(0);
    A.row(1) = xl.y() * P1.row(2) - P1.row(1);
    A.row(2) = xr.x() * P2.row(2) - P2.row(0);
    A.row(3) = xr.y() * P2.row(2) - P2.row(1);
    // Rows scaled to unit norm: the smallest singular vector then weighs both views alike.
    for (int r = 0; r < 4; ++r) A.row(r).normalize();
    const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
    const Eigen::Vector4d X = svd.matrixV().col(3);
    if (!(std::abs(X(3)) > 1e-12 * X.head<3>().norm())) {
      ++out.rejected_depth;  // at infinity
      continue;
    }
    const Vec3 p = X.head<3>() / X(3);
    const Vec3 pr = c.R * p + c.T;
    if (!p.allFinite() || !(p.z() > o.min_depth) || !(pr.z() > o.min_depth) ||
        !(p.z() <= o.max_depth)) {
      ++out.rejected_depth;
      continue;
    }
    const Vec2 ul = (c.M1 * p).hnormalized(), ur = (c.M2 * pr).hnormalized();
    const double err = std::max((ul - left[i]).norm(), (ur - right[i]).norm());
    if (!(err <= o.max_reprojection_error)) {
      ++out.rejected_reprojection;
      continue;
    }
    out.points.push_back(p);
    out.index.push_back(i);
    out.reprojection_error.push_back(err);
  }
  return out;
}

Triangulation triangulate(const StereoCalibration& c, const std::vector<Vec2>& left,
                          const std::vector<Vec2>& right, const TriangulationOptions& o) {
  if (left.size() != right.size())
    throw InputError("triangulate", std::to_string(left.size()) + " left pixels but " +
                                        std::to_string(right.size()) + " right pixels");
  return triangulate_undistorted(c, undistort_pixels(c, Camera::kLeft, left),
                                 undistort_pixels(c, Camera::kRight, right), o);
}

}  // namespace ugrasp::vision
