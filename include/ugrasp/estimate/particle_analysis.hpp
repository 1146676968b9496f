// What the particle set says about the pose (paper §3.3): clusters, symmetry pruning, mean and
// covariance, principal axes of the spread, and the readiness-to-grasp decision.
//
//  0. Only the heaviest particles holding all but `negligible_weight` of the weight take part.
//  1. Fold: every particle is replaced by its symmetric equivalent (pose·S, S in the shape's
//     group, twist about a continuous axis) closest to the heaviest particle, and the element S
//     is recorded. Twins then coincide.
//  2. Modes: a neighbourhood graph links two folded particles within `link_radius` times the
//     final δ-ball radius in both translation and rotation (the Scaling Series metric,
//     pose_ball.hpp); its connected components are the modes of the set modulo symmetry. The
//     `max_linked_particles` heaviest are linked exhaustively, each lighter one to the first of
//     them within reach (its own ball of V_N first).
//  3. Clusters = (mode, element) groups, weights summed: a mode's groups are symmetric twins
//     (their count is at most the group order and their relative transforms are group elements
//     by construction; the residual between their means is reported). When the set has a
//     single significant mode the clusters are consistent with the symmetries and only the
//     heaviest one is kept (§3.3). Otherwise the set is genuinely multimodal: every particle is
//     kept (folded for the statistics) and the pose is not ready to grasp.
//     A mode that straddles a sector boundary (equally far from two images of the heaviest
//     particle, e.g. 90° about an axis of a box) is folded into two pieces and counted twice.
//     Why fold before linking, not link then compare cluster means: the final set samples broad
//     posteriors sparsely, so a single mode breaks into many fragments whose means match no
//     symmetry element within any useful tolerance (docs/estimate.md).
//  4. Statistics of the kept particles (weights renormalised): the weighted quaternion mean of
//     Markley et al. 2007 (eigenvector of Σ wᵢ qᵢqᵢᵀ with the largest eigenvalue; reference
//     §3.1), orientation deviations in the log map at the mean (reference §3.2), position mean
//     and covariance, and a 6×6 covariance in (x, y, z, rx, ry, rz) order: the rotation part is
//     the world-frame rotation vector ω with Rᵢ = exp([ω]×)·R̄, REP-103 / ROS
//     PoseWithCovariance's fixed-axis convention. About a continuous symmetry axis k the twist
//     of each particle is unobservable and arbitrary; it is removed first (each rotation is
//     replaced by its equivalent closest to the mean), so the covariance is 0 along R̄k.
//  5. PCA of the position and orientation covariances (standard deviations, decreasing, with
//     their world-frame axes); an orientation axis within `symmetry_axis_tolerance` of the
//     continuous symmetry axis is discarded (paper §3.3, Fig. 4), all three for an isotropic
//     shape.
//  6. Readiness (docs/design.md "Readiness", §3.3): position std along its main axis <= 1 cm and
//  the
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

/// docs/design.md "Readiness" thresholds (paper §3.3, found empirically for iCub with Appendix A's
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
  /// default 4: the balls of V_N are resampled from a thinned cover and lie 1.1–1.4 δ from
  /// their nearest neighbour (median; 90 % below 2.4 δ, docs/estimate.md), so 4 δ joins them
  /// into their components, while symmetric twins (>= 90° apart, about 28 δ_r) never link.
  double link_radius = 4.0;
  /// Modes and twins lighter than this (fraction of the total weight) do not count as
  /// significant: a lighter secondary mode does not make the set multimodal (it is reported,
  /// and dropped with the other clusters). Range [0, 1); default 0.05: the robust grasp score
  /// Σ wᵢ p(S | T, Xᵢ) (Eq. 7) cannot move by more than the mode's weight.
  double min_cluster_weight = 0.05;
  /// The lightest particles holding together at most this fraction of the weight are left out
  /// (cluster -1): the final cover's tail. Range [0, 0.01]; default 1e-6.
  double negligible_weight = 1e-6;
  /// The heaviest this many particles are linked exhaustively; each lighter one joins the mode
  /// of the first of them within the link distance (or stays alone). Bounds the graph's cost
  /// (single linkage over n particles is O(n²) when the set is dense: a 20 000-particle set
  /// took 3 s). Range >= 1; default 3000.
  std::size_t max_linked_particles = 3000;
  /// Threads for attaching the lighter particles to the modes (0 = hardware concurrency;
  /// estimate_pose passes ScalingSeriesParams::threads when this is 0). The result does not
  /// depend on it.
  unsigned threads = 0;
  /// An orientation principal axis within this angle (rad) of the continuous symmetry axis is
  /// discarded. Range (0, π/2]; default 20°.
  double symmetry_axis_tolerance = 20.0 * kPi / 180.0;
  /// The mode summary (ModeSummary) lists the heaviest clusters that together hold this
  /// fraction of the weight... Range (0, 1]; default 0.99.
  double summary_weight = 0.99;
  /// ...but at most this many of them (a broad horse posterior needs ~700 clusters for 99 %).
  /// Range >= 1; default 10.
  std::size_t max_summary_modes = 10;
  ReadinessThresholds readiness;
};

/// Throws std::invalid_argument naming the first parameter out of range.
void validate(const AnalysisParams& params);

struct ParticleCluster {
  std::size_t size = 0;
  double weight = 0.0;
  Pose mean;
  bool kept = false;
  /// For a cluster of the main mode: the index into Symmetry::rotations of the element S that
  /// maps the heaviest cluster onto this one (pose → pose·S; 0 for the heaviest itself); -1 for
  /// a cluster of another mode.
  int symmetry_element = -1;
  /// Rotation (rad, modulo the continuous axis) between this cluster's mean and the heaviest
  /// cluster's mean moved by S (for another mode: the plain rotation between the means).
  double symmetry_residual = 0.0;
};

/// A cluster as a person reads it (ModeSummary).
struct SummaryMode {
  std::size_t cluster = 0;  // index into ParticleAnalysis::clusters
  std::size_t size = 0;
  double weight = 0.0;
  Pose mean;
  bool kept = false;
  /// Principal standard deviations (decreasing) of its particles' positions (m) and
  /// orientations (rad, world-frame rotation vector about its mean; 0 about a continuous axis).
  Vec3 position_std = Vec3::Zero();
  Vec3 orientation_std = Vec3::Zero();
};

/// The clusters that carry the weight: the heaviest ones, in decreasing weight, until they hold
/// AnalysisParams::summary_weight of it (at most max_summary_modes), and everything else
/// summed: the other clusters and the negligible tail (cluster −1).
struct ModeSummary {
  std::vector<SummaryMode> modes;
  std::size_t rest_clusters = 0;
  std::size_t rest_particles = 0;
  double rest_weight = 0.0;  // 1 − Σ modes' weights, up to rounding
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
  /// The set has one significant mode (its clusters are symmetric twins): only the heaviest
  /// cluster is kept.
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
  /// The few clusters that hold the weight (the full labelling is `clusters` and `cluster_of`).
  ModeSummary summary;
};

/// The weighted Markley mean (eigenvector of Σ wᵢ qᵢqᵢᵀ of largest eigenvalue), sign chosen
/// with w >= 0. Independent of each qᵢ's sign. Throws std::invalid_argument on empty input or
/// a non-positive total weight.
Quat markley_mean(const std::vector<Quat>& rotations, const std::vector<double>& weights);

/// §3.3 on a weighted particle set. `metric` must be the one the set was sampled with (its
/// fold), `final_radius` the set's δ (ScalingSeriesResult::final_radius).
ParticleAnalysis analyze_particles(const std::vector<Particle>& particles, const Symmetry& symmetry,
                                   const PoseBallMetric& metric, const BallRadius& final_radius,
                                   const AnalysisParams& params = {});

/// The mode summary of an analysed set (analyze_particles fills ParticleAnalysis::summary with
/// it): `analysis` must be analyze_particles(particles, symmetry, ...).
ModeSummary summarize_modes(const std::vector<Particle>& particles,
                            const ParticleAnalysis& analysis, const Symmetry& symmetry,
                            double summary_weight = 0.99, std::size_t max_modes = 10);

/// Convenience: the same on a ScalingSeriesResult.
ParticleAnalysis analyze_particles(const ScalingSeriesResult& result, const Symmetry& symmetry,
                                   const AnalysisParams& params = {});

}  // namespace ugrasp::estimate
