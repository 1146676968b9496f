// What the particle set says about the pose (paper §3.3): clusters, symmetry pruning, mean and
// covariance, principal axes of the spread, and the readiness-to-grasp decision.
//
//  1. Clusters: a neighbourhood graph links two balls of V_N (or two particles) when they are
//     within `link_radius` times the final δ-ball radius in both translation and rotation (the
//     Scaling Series metric, pose_ball.hpp); its connected components are the clusters, their
//     weights summed.
//  2. Symmetry: when every significant cluster is the heaviest one moved by an element of the
//     shape's symmetry group (cluster count <= group order; relative rotation of the cluster
//     means within `symmetry_angle_tolerance` of an element, positions within
//     `symmetry_position_tolerance`), only the heaviest cluster is kept. Otherwise the set is
//     genuinely multimodal: everything is kept and the pose is not ready to grasp.
//  3. Statistics of the kept particles (weights renormalised): the weighted quaternion mean of
//     Markley et al. 2007 (eigenvector of Σ wᵢ qᵢqᵢᵀ with the largest eigenvalue; reference
//     §3.1), orientation deviations in the log map at the mean (reference §3.2), position mean
//     and covariance, and a 6×6 covariance in (x, y, z, rx, ry, rz) order: the rotation part is
//     the world-frame rotation vector ω with Rᵢ = exp([ω]×)·R̄, REP-103 / ROS
//     PoseWithCovariance's fixed-axis convention. About a continuous symmetry axis k the twist
//     of each particle is unobservable and arbitrary; it is removed first (each rotation is
//     replaced by its equivalent closest to the mean), so the covariance is 0 along R̄k.
//  4. PCA of the position and orientation covariances (standard deviations, decreasing, with
//     their world-frame axes); an orientation axis within `symmetry_axis_tolerance` of the
//     continuous symmetry axis is discarded (paper §3.3, Fig. 4), all three for an isotropic
//     shape.
//  5. Readiness (DESIGN "Readiness", §3.3): position std along its main axis <= 1 cm and the
//     orientation std along the second remaining axis < 5° (the first may be large).
//
// Thread-safety: pure functions of their arguments.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/estimate/pose_ball.hpp"
#include "ugrasp/estimate/scaling_series.hpp"
#include "ugrasp/shape/shape.hpp"

namespace ugrasp::estimate {

/// DESIGN "Readiness" thresholds (paper §3.3, found empirically for iCub with Appendix A's
/// parameters).
struct ReadinessThresholds {
  /// Largest position standard deviation along the main axis (m). Default 1 cm (§3.3: "about
  /// 1 cm is good enough"). Range > 0.
  double max_position_std = 0.01;
  /// The orientation standard deviation along the second axis must be below this (rad).
  /// Default 5° (§3.3). Range > 0.
  double max_second_orientation_std = 5.0 * kPi / 180.0;
};

struct AnalysisParams {
  /// Graph edge length in units of the final δ-ball radius (both components). Range > 0;
  /// default 2: two draws of the same final ball are always linked, balls that overlap chain.
  double link_radius = 2.0;
  /// Clusters lighter than this (total weight) are not tested against the symmetries and are
  /// dropped when the rest is symmetric. Range [0, 1); default 0.01.
  double min_cluster_weight = 0.01;
  /// A cluster is a symmetric twin of the heaviest when its mean rotation is within this angle
  /// (rad) of the heaviest's mean times a symmetry element (modulo the continuous axis) ...
  /// Range > 0; default 10° (about 3 final δ_r of Appendix A's schedule).
  double symmetry_angle_tolerance = 10.0 * kPi / 180.0;
  /// ... and its mean position within this distance (m). Range > 0; default 1 cm.
  double symmetry_position_tolerance = 0.01;
  /// An orientation principal axis within this angle (rad) of the continuous symmetry axis is
  /// discarded. Range (0, π/2]; default 20°.
  double symmetry_axis_tolerance = 20.0 * kPi / 180.0;
  ReadinessThresholds readiness;
};

/// Throws std::invalid_argument naming the first parameter out of range.
void validate(const AnalysisParams& params);

struct ParticleCluster {
  std::size_t size = 0;
  double weight = 0.0;
  Pose mean;
  bool kept = false;
  /// Index into Symmetry::rotations of the element that maps the heaviest cluster onto this
  /// one (0 for the heaviest itself), or -1 when none matches.
  int symmetry_element = -1;
  /// Rotation residual (rad) of that match, modulo the continuous axis.
  double symmetry_residual = 0.0;
};

struct PoseSpread {
  /// Position standard deviations (m), decreasing, and their world-frame axes (columns).
  Vec3 position_std = Vec3::Zero();
  Mat3 position_axes = Mat3::Identity();
  /// Orientation standard deviations (rad), decreasing, and their world-frame rotation axes.
  Vec3 orientation_std = Vec3::Zero();
  Mat3 orientation_axes = Mat3::Identity();
  /// Axes that are a continuous symmetry of the shape (not counted by readiness).
  std::array<bool, 3> orientation_discarded{false, false, false};
};

struct Readiness {
  bool ready = false;
  std::string reason;
  double position_std = 0.0;            // main axis (m)
  double first_orientation_std = 0.0;   // largest remaining (rad), 0 if none remains
  double second_orientation_std = 0.0;  // second remaining (rad), 0 if fewer than two remain
};

struct ParticleAnalysis {
  /// Sorted by decreasing weight.
  std::vector<ParticleCluster> clusters;
  /// Cluster index of each input particle.
  std::vector<int> cluster_of;
  /// The significant clusters are symmetric twins: only the heaviest is kept.
  bool symmetric = true;
  /// Indices of the kept particles and their total weight in the input set.
  std::vector<std::size_t> kept;
  double kept_weight = 0.0;
  /// Mean pose of the kept particles and covariances (world frame).
  Pose mean;
  Mat3 position_covariance = Mat3::Zero();
  Mat3 orientation_covariance = Mat3::Zero();
  /// (x, y, z, rx, ry, rz); rotation as the world-frame rotation vector about the mean.
  Mat6 covariance = Mat6::Zero();
  PoseSpread spread;
  Readiness readiness;
};

/// The weighted Markley mean (eigenvector of Σ wᵢ qᵢqᵢᵀ of largest eigenvalue), sign chosen
/// with w >= 0. Independent of each qᵢ's sign. Throws std::invalid_argument on empty input or
/// a non-positive total weight.
Quat markley_mean(const std::vector<Quat>& rotations, const std::vector<double>& weights);

/// §3.3 on a weighted particle set. `metric` must be the one the set was sampled with (its
/// fold), `final_radius` the set's δ (ScalingSeriesResult::final_radius). With `centres` (the
/// balls of V_N, ScalingSeriesResult::support_centres, and Particle::ball valid) the graph
/// links overlapping balls and each particle joins its ball's component: the clusters are the
/// connected components of V_N itself, which a thinned cover (max_particles) cannot fragment.
/// Without, it links the particles themselves.
ParticleAnalysis analyze_particles(const std::vector<Particle>& particles, const Symmetry& symmetry,
                                   const PoseBallMetric& metric, const BallRadius& final_radius,
                                   const AnalysisParams& params = {},
                                   const std::vector<Pose>* centres = nullptr);

/// Convenience: the same on a ScalingSeriesResult (with its support centres).
ParticleAnalysis analyze_particles(const ScalingSeriesResult& result, const Symmetry& symmetry,
                                   const AnalysisParams& params = {});

}  // namespace ugrasp::estimate
