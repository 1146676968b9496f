// Shared helpers for the estimate tests: an iCub-like viewpoint, object poses in front of it, and
// the four objects of data/objects/.
#pragma once

#include <cmath>
#include <string>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/io/shape_spec.hpp"
#include "ugrasp/shape/any_shape.hpp"
#include "ugrasp/shape/symmetry.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp::estimate::testing {

/// The iCub v2 cyclopean eye position in the root frame at q = 0 (docs/design.md "iCub facts": eye
/// centres (-0.0564, ±0.034, 0.34685) m). Objects in front of the robot have x < 0.
inline const Vec3 kEye(-0.0564, 0.0, 0.34685);

/// A pose in front of and below the eyes, 0.3–0.4 m away (the iCub looking at a table), with a
/// uniformly random orientation.
inline Pose random_pose_in_front(Rng& rng) {
  const Vec3 dir = Vec3(-1.0, rng.uniform(-0.4, 0.4), rng.uniform(-1.2, -0.6)).normalized();
  return Pose(rng.rotation(), kEye + dir * rng.uniform(0.3, 0.4));
}

inline AnyShape load_object(const std::string& name) {
  return io::load_shape(std::string(UGRASP_DATA_DIR) + "/objects/" + name + ".yaml");
}

/// The 3D ellipsoid holding the probability of ±2σ in one dimension (95.45 %): Mahalanobis
/// radius √(χ²₃ quantile).
inline constexpr double kTwoSigma3d = 2.7955;

/// How the truth sits in an estimate: the best particle's errors and the truth's Mahalanobis
/// distances from the kept cluster's mean under its position and orientation covariances
/// (orientation: the world-frame rotation vector from the mean to the truth's symmetric
/// equivalent closest to it; a variance floor of (1e-6)² keeps folded axes invertible).
struct TruthCheck {
  double best_position_error = 0.0;  // m
  double best_rotation_error = 0.0;  // rad, modulo symmetry
  double position_mahalanobis = 0.0;
  double orientation_mahalanobis = 0.0;
  bool within_two_sigma() const {
    return position_mahalanobis <= kTwoSigma3d && orientation_mahalanobis <= kTwoSigma3d;
  }
  bool best_within(double metres, double radians) const {
    return best_position_error <= metres && best_rotation_error <= radians;
  }
};

inline TruthCheck check_truth(const PoseEstimate& est, const Pose& truth, const Symmetry& sym) {
  TruthCheck c;
  c.best_position_error = (est.series.best.pose.translation - truth.translation).norm();
  c.best_rotation_error =
      rotation_error_modulo_symmetry(est.series.best.pose.rotation, truth.rotation, sym);
  const Vec3 d = truth.translation - est.analysis.mean.translation;
  const Mat3 floor = 1e-12 * Mat3::Identity();
  c.position_mahalanobis =
      std::sqrt(d.dot((est.analysis.position_covariance + floor).inverse() * d));
  if (!sym.isotropic) {
    const Quat q = closest_symmetric_rotation(est.analysis.mean.rotation, truth.rotation, sym);
    const Vec3 w = log_so3(q * est.analysis.mean.rotation.conjugate());
    Vec3 wr = w;
    if (sym.axis) {  // the twist about the axis is unobservable: drop it
      const Vec3 k = est.analysis.mean.rotation * *sym.axis;
      wr = w - k * k.dot(w);
    }
    c.orientation_mahalanobis =
        std::sqrt(wr.dot((est.analysis.orientation_covariance + floor).inverse() * wr));
  }
  return c;
}

/// Some particle within 1 cm and 10° of the truth (modulo symmetry).
inline bool covered(const PoseEstimate& est, const Pose& truth, const Symmetry& sym) {
  for (const Particle& p : est.series.particles)
    if ((p.pose.translation - truth.translation).norm() <= 0.01 &&
        rotation_error_modulo_symmetry(p.pose.rotation, truth.rotation, sym) <= 10 * kPi / 180)
      return true;
  return false;
}

/// A box-shaped object resting on a table (top at z = 0, 1 × 1 m, 5 cm thick) in one of its six
/// stable poses with a random yaw, 0.25–0.40 m in front of the eye: `object_points` synthetic
/// points of it (σ = 5 mm) followed by `table_points` points on the table top (σ = 5 mm) within
/// 6 cm of the object's footprint but outside it (segmentation leftovers).
struct TableScene {
  Pose truth;
  PriorBox table;
  std::vector<Vec3> points;
};

template <Shape S>
TableScene table_scene(const S& shape, std::size_t object_points, std::size_t table_points,
                       std::uint64_t seed) {
  TableScene sc;
  sc.table = {"table", Pose(Quat::Identity(), Vec3(-0.35, 0.0, -0.025)), Vec3(1.0, 1.0, 0.05)};
  Rng rng(seed);
  static const Vec3 kAxes[6] = {Vec3::UnitX(),  Vec3::UnitY(),  Vec3::UnitZ(),
                                -Vec3::UnitX(), -Vec3::UnitY(), -Vec3::UnitZ()};
  const Vec3 down = kAxes[static_cast<std::size_t>(rng.uniform(0.0, 6.0)) % 6];
  const Quat rest = Quat::FromTwoVectors(down, -Vec3::UnitZ());
  const Quat q = Quat(Eigen::AngleAxisd(rng.uniform(-kPi, kPi), Vec3::UnitZ())) * rest;
  // Lift so that the lowest point of the bounding box touches z = 0.
  const Eigen::AlignedBox3d bb = shape.bounding_box();
  double low = 1e9;
  Vec3 half_xy = Vec3::Zero();
  for (int c = 0; c < 8; ++c) {
    const Vec3 w = q * bb.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
    low = std::min(low, w.z());
    half_xy = half_xy.cwiseMax(w.cwiseAbs());
  }
  sc.truth = Pose(q, Vec3(rng.uniform(-0.40, -0.28), rng.uniform(-0.1, 0.1), -low));
  synth::SynthOptions o;
  o.points = object_points;
  o.sigma = 0.005;
  o.seed = seed * 7 + 1;
  sc.points = synth::make_synthetic_cloud(shape, sc.truth, kEye, o).points;
  while (sc.points.size() < object_points + table_points) {
    const Vec3 d(rng.uniform(-half_xy.x() - 0.06, half_xy.x() + 0.06),
                 rng.uniform(-half_xy.y() - 0.06, half_xy.y() + 0.06), 0.0);
    if (std::abs(d.x()) < half_xy.x() && std::abs(d.y()) < half_xy.y()) continue;  // under it
    const Vec3 p = sc.truth.translation + Vec3(d.x(), d.y(), -sc.truth.translation.z());
    sc.points.push_back(p + 0.005 * Vec3(rng.normal(), rng.normal(), rng.normal()));
  }
  return sc;
}

}  // namespace ugrasp::estimate::testing
