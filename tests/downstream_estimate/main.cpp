// Brings its own shape to the pose estimator, as a user with their own geometry would: a brick
// (a box of three different sides) written here, not ugrasp's Box, satisfying ugrasp::Shape.
// Points are drawn on the faces a camera sees, with noise; the estimate must find the pose to
// within 1 cm and 10 degrees (up to the brick's symmetries) and fit the points. Exits non-zero on
// any mismatch.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <ugrasp/estimate/estimate.hpp>
#include <ugrasp/shape/shape.hpp>
#include <vector>

namespace {

using ugrasp::SurfacePoint;
using ugrasp::Vec3;

class Brick {
 public:
  explicit Brick(const Vec3& sides) : half_(0.5 * sides) {
    const Vec3 x = Vec3::UnitX(), y = Vec3::UnitY(), z = Vec3::UnitZ();
    const auto rx = ugrasp::Quat(Eigen::AngleAxisd(ugrasp::kPi, x));
    const auto ry = ugrasp::Quat(Eigen::AngleAxisd(ugrasp::kPi, y));
    const auto rz = ugrasp::Quat(Eigen::AngleAxisd(ugrasp::kPi, z));
    symmetry_.rotations = {ugrasp::Quat::Identity(), rx, ry, rz};
  }

  SurfacePoint closest(const Vec3& q) const { return closest_over_faces(q, nullptr); }
  SurfacePoint closest_visible(const Vec3& q, const Vec3& viewpoint) const {
    return closest_over_faces(q, &viewpoint);
  }
  SurfacePoint sample_surface(ugrasp::Rng& rng) const {
    double u = rng.uniform() * area();
    int face = 0;
    for (; face < 5; ++face) {
      u -= face_area(face);
      if (u < 0.0) break;
    }
    const int a = face / 2, b = (a + 1) % 3, c = (a + 2) % 3;
    SurfacePoint p;
    p.point[a] = sign(face) * half_[a];
    p.point[b] = rng.uniform(-half_[b], half_[b]);
    p.point[c] = rng.uniform(-half_[c], half_[c]);
    p.normal = normal(face);
    return p;
  }
  double area() const {
    double s = 0.0;
    for (int f = 0; f < 6; ++f) s += face_area(f);
    return s;
  }
  double bounding_radius() const { return half_.norm(); }
  Eigen::AlignedBox3d bounding_box() const { return Eigen::AlignedBox3d(-half_, half_); }
  const ugrasp::Symmetry& symmetry() const { return symmetry_; }

 private:
  // Face f lies on the plane x_a = ±half_a with a = f / 2, + for even f.
  static double sign(int f) { return f % 2 == 0 ? 1.0 : -1.0; }
  static Vec3 normal(int f) { return sign(f) * Vec3::Unit(f / 2); }
  double face_area(int f) const {
    const int a = f / 2;
    return 4.0 * half_[(a + 1) % 3] * half_[(a + 2) % 3];
  }
  // The closest point over all faces, or over those facing the viewpoint (n . (v - x) > 0, the
  // same for every point of a planar face).
  SurfacePoint closest_over_faces(const Vec3& q, const Vec3* viewpoint) const {
    SurfacePoint best;
    best.found = false;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (int f = 0; f < 6; ++f) {
      const int a = f / 2;
      if (viewpoint && !(sign(f) * (*viewpoint)[a] - half_[a] > 0.0)) continue;
      Vec3 x = q.cwiseMax(-half_).cwiseMin(half_);
      x[a] = sign(f) * half_[a];
      const double d2 = (x - q).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = {x, normal(f), true};
      }
    }
    return best;
  }

  Vec3 half_;
  ugrasp::Symmetry symmetry_;
};

static_assert(ugrasp::Shape<Brick>);

// The rotation error up to the brick's symmetries: min over S of angle(R_est, R_truth S).
double rotation_error(const ugrasp::Quat& estimate, const ugrasp::Quat& truth, const Brick& b) {
  double e = ugrasp::kPi;
  for (const ugrasp::Quat& s : b.symmetry().rotations)
    e = std::min(e, ugrasp::rotation_angle(estimate, truth * s));
  return e;
}

}  // namespace

int main() {
  const Brick brick(Vec3(0.06, 0.04, 0.09));
  const Vec3 eye(-0.05, 0.0, 0.35);
  const ugrasp::Pose truth(ugrasp::Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized())),
                           Vec3(-0.35, 0.05, 0.0));

  // 60 points on the faces the eye sees, 2 mm noise.
  ugrasp::Rng rng(7);
  const Vec3 eye_in_brick = truth.inverse_apply(eye);
  std::vector<Vec3> cloud;
  while (cloud.size() < 60) {
    const SurfacePoint p = ugrasp::sample_visible(brick, eye_in_brick, rng);
    if (!p.found) return 1;
    cloud.push_back(truth * p.point + 0.002 * Vec3(rng.normal(), rng.normal(), rng.normal()));
  }

  ugrasp::estimate::EstimateOptions options;
  options.series.seed = 3;
  options.series.threads = 2;
  const ugrasp::estimate::PoseEstimate est =
      ugrasp::estimate::estimate_pose(brick, cloud, eye, options);
  const ugrasp::Pose& best = est.series.best.pose;

  const double position_error = (best.translation - truth.translation).norm();
  const double angle_error = rotation_error(best.rotation, truth.rotation, brick);
  double rms = 0.0;  // distance of the points to the brick at the estimated pose
  for (const Vec3& x : cloud) {
    const Vec3 local = best.inverse_apply(x);
    rms += (brick.closest(local).point - local).squaredNorm();
  }
  rms = std::sqrt(rms / static_cast<double>(cloud.size()));
  std::printf(
      "own Brick shape, %zu points: best pose %.2f mm / %.2f deg from the truth, points %.2f mm "
      "rms from the surface, fit %s, %zu particles\n",
      cloud.size(), 1e3 * position_error, angle_error * 180.0 / ugrasp::kPi, 1e3 * rms,
      est.fit.consistent ? "consistent" : "failed", est.series.particles.size());
  const bool ok = position_error < 0.01 && angle_error < 10.0 * ugrasp::kPi / 180.0 &&
                  rms < 0.004 && est.fit.consistent && est.points == cloud.size();
  return ok ? 0 : 1;
}
