// §3.3 on hand-made particle sets with known answers: Markley mean, covariances and PCA,
// symmetric clusters, the continuous-axis discard, and the readiness rule.
#include <gtest/gtest.h>

#include <cmath>

#include "ugrasp/estimate/particle_analysis.hpp"

namespace ugrasp::estimate {
namespace {

constexpr double kDeg = kPi / 180.0;

Vec3 gaussian(Rng& rng, const Vec3& std_dev, const Mat3& axes) {
  return axes *
         Vec3(rng.normal() * std_dev.x(), rng.normal() * std_dev.y(), rng.normal() * std_dev.z());
}

// n particles: position ~ N(centre, axes diag(pos_std²) axesᵀ), rotation exp(ω)·r0 with ω the
// same in the world frame; equal weights summing to `total`.
std::vector<Particle> gaussian_cloud(Rng& rng, int n, const Pose& centre, const Vec3& pos_std,
                                     const Vec3& rot_std, const Mat3& axes, double total = 1.0) {
  std::vector<Particle> out;
  for (int i = 0; i < n; ++i) {
    Particle p;
    p.pose = Pose(exp_so3(gaussian(rng, rot_std, axes)) * centre.rotation,
                  centre.translation + gaussian(rng, pos_std, axes));
    p.weight = total / n;
    out.push_back(p);
  }
  return out;
}

Symmetry identity_only() { return Symmetry{}; }

TEST(MarkleyMean, RecoversTheRotationWhateverTheSigns) {
  Rng rng(3);
  const Quat truth(Eigen::AngleAxisd(2.0, Vec3(1, -2, 0.5).normalized()));
  std::vector<Quat> qs;
  std::vector<double> w;
  for (int i = 0; i < 2000; ++i) {
    Quat q = exp_so3(gaussian(rng, Vec3::Constant(0.1), Mat3::Identity())) * truth;
    if (rng.uniform() < 0.5) q.coeffs() = -q.coeffs();
    qs.push_back(q);
    w.push_back(rng.uniform(0.5, 1.5));
  }
  EXPECT_LT(rotation_angle(markley_mean(qs, w), truth), 0.01);
  // Two rotations ±a about z with equal weights average to the identity.
  const Quat a(Eigen::AngleAxisd(0.6, Vec3::UnitZ())), b(Eigen::AngleAxisd(-0.6, Vec3::UnitZ()));
  const Quat m = markley_mean({a, Quat(-b.coeffs())}, {1.0, 1.0});
  EXPECT_LT(rotation_angle(m, Quat::Identity()), 1e-12);
  EXPECT_GE(m.w(), 0.0);
  EXPECT_THROW(markley_mean({}, {}), std::invalid_argument);
  EXPECT_THROW(markley_mean({a}, {0.0}), std::invalid_argument);
}

// Mean, covariance, PCA of an anisotropic Gaussian set; the 6×6 layout.
TEST(ParticleAnalysis, RecoversMeanCovarianceAndAxes) {
  Rng rng(8);
  const Mat3 axes = Quat(Eigen::AngleAxisd(0.9, Vec3(0.2, 1, -0.4).normalized())).matrix();
  const Pose centre(Quat(Eigen::AngleAxisd(1.3, Vec3(1, 1, 1).normalized())),
                    Vec3(-0.3, 0.05, -0.02));
  const Vec3 pos_std(0.012, 0.006, 0.002), rot_std(20 * kDeg, 6 * kDeg, 2 * kDeg);
  const auto particles = gaussian_cloud(rng, 8000, centre, pos_std, rot_std, axes);
  // One ball the size of everything: a single cluster.
  const ParticleAnalysis an =
      analyze_particles(particles, identity_only(), PoseBallMetric(), {0.05, 1.0});
  ASSERT_EQ(an.clusters.size(), 1u);
  EXPECT_TRUE(an.symmetric);
  EXPECT_NEAR(an.kept_weight, 1.0, 1e-9);
  EXPECT_LT((an.mean.translation - centre.translation).norm(), 0.0005);
  EXPECT_LT(rotation_angle(an.mean.rotation, centre.rotation), 0.01);
  const PoseSpread& s = an.spread;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(s.position_std[k], pos_std[k], 0.03 * pos_std[k]) << k;
    EXPECT_NEAR(s.orientation_std[k], rot_std[k], 0.05 * rot_std[k]) << k;
    EXPECT_GT(std::abs(s.position_axes.col(k).dot(axes.col(k))), 0.99) << k;
    EXPECT_GT(std::abs(s.orientation_axes.col(k).dot(axes.col(k))), 0.99) << k;
    EXPECT_FALSE(s.orientation_discarded[k]);
  }
  const Mat3 pos_block = an.covariance.topLeftCorner(3, 3);
  const Mat3 rot_block = an.covariance.bottomRightCorner(3, 3);
  const Mat3 cross_block = an.covariance.topRightCorner(3, 3);
  EXPECT_TRUE(pos_block.isApprox(an.position_covariance));
  EXPECT_TRUE(rot_block.isApprox(an.orientation_covariance));
  EXPECT_LT((an.covariance - an.covariance.transpose()).norm(), 1e-15);
  // Independent position and rotation noise: small cross terms.
  EXPECT_LT(cross_block.cwiseAbs().maxCoeff(), 0.05 * pos_std[0] * rot_std[0]);
  // 12 mm on the main position axis > 10 mm: not ready, and the reason says why.
  EXPECT_FALSE(an.readiness.ready);
  EXPECT_NE(an.readiness.reason.find("position std 12."), std::string::npos) << an.readiness.reason;
}

// Cylinder-like symmetry {I, Rx(π)} + axis z: two twin clusters, the heavier kept; the twist
// about the axis is arbitrary in the particles and its axis is discarded.
TEST(ParticleAnalysis, SymmetricTwinsKeepTheHeavierCluster) {
  Rng rng(21);
  Symmetry sym;
  sym.rotations.push_back(Quat(Eigen::AngleAxisd(kPi, Vec3::UnitX())));
  sym.axis = Vec3::UnitZ();
  const Pose centre(Quat(Eigen::AngleAxisd(0.7, Vec3(0.3, 1, 0).normalized())),
                    Vec3(-0.32, 0.0, -0.05));
  const Mat3 axes = Mat3::Identity();
  std::vector<Particle> particles =
      gaussian_cloud(rng, 3000, centre, Vec3(0.004, 0.003, 0.002), Vec3(3, 2, 1) * kDeg, axes, 0.6);
  const Pose twin(centre.rotation * sym.rotations[1], centre.translation);
  auto second =
      gaussian_cloud(rng, 2000, twin, Vec3(0.004, 0.003, 0.002), Vec3(3, 2, 1) * kDeg, axes, 0.4);
  particles.insert(particles.end(), second.begin(), second.end());
  // Random twists about each particle's own axis change nothing physical.
  for (Particle& p : particles)
    p.pose.rotation =
        p.pose.rotation * Quat(Eigen::AngleAxisd(rng.uniform(-kPi, kPi), Vec3::UnitZ()));
  const PoseBallMetric metric(sym, true);
  const ParticleAnalysis an = analyze_particles(particles, sym, metric, {0.01, 0.15});
  ASSERT_EQ(an.clusters.size(), 2u);
  EXPECT_TRUE(an.symmetric);
  EXPECT_NEAR(an.clusters[0].weight, 0.6, 1e-9);
  EXPECT_TRUE(an.clusters[0].kept);
  EXPECT_FALSE(an.clusters[1].kept);
  EXPECT_EQ(an.clusters[1].symmetry_element, 1);
  EXPECT_LT(an.clusters[1].symmetry_residual, 2 * kDeg);
  EXPECT_EQ(an.kept.size(), 3000u);
  EXPECT_NEAR(an.kept_weight, 0.6, 1e-9);
  // The axis of the mean is the cluster's axis; exactly one orientation axis, the symmetry axis,
  // is discarded and it carries no spread (twists folded).
  EXPECT_LT(std::acos(std::min(
                1.0, (an.mean.rotation * Vec3::UnitZ()).dot(centre.rotation * Vec3::UnitZ()))),
            0.5 * kDeg);
  int discarded = 0;
  for (int k = 0; k < 3; ++k) {
    if (!an.spread.orientation_discarded[k]) continue;
    ++discarded;
    EXPECT_LT(an.spread.orientation_std[k], 1e-6);
    EXPECT_GT(std::abs(an.spread.orientation_axes.col(k).dot(an.mean.rotation * Vec3::UnitZ())),
              0.99);
  }
  EXPECT_EQ(discarded, 1);
  // Position std 4 mm, second remaining orientation axis well under 5°: ready.
  EXPECT_TRUE(an.readiness.ready) << an.readiness.reason;
  EXPECT_NE(an.readiness.reason.find("heaviest kept"), std::string::npos);
}

// A box-like group {I, Rx, Ry, Rz (π)}: a second cluster rotated by 90° about z is no symmetry of
// a box with distinct sides, so nothing is dropped and the pose is not ready.
TEST(ParticleAnalysis, ClustersThatAreNoSymmetryKeepEverything) {
  Rng rng(5);
  Symmetry sym;
  sym.rotations = {Quat::Identity(), Quat(0, 1, 0, 0), Quat(0, 0, 1, 0), Quat(0, 0, 0, 1)};
  const Pose centre(Quat(Eigen::AngleAxisd(0.2, Vec3::UnitY())), Vec3(-0.3, 0.1, 0.0));
  std::vector<Particle> particles = gaussian_cloud(rng, 2000, centre, Vec3::Constant(0.002),
                                                   Vec3::Constant(kDeg), Mat3::Identity(), 0.7);
  const Pose other(centre.rotation * Quat(Eigen::AngleAxisd(0.5 * kPi, Vec3::UnitZ())),
                   centre.translation);
  auto second = gaussian_cloud(rng, 1000, other, Vec3::Constant(0.002), Vec3::Constant(kDeg),
                               Mat3::Identity(), 0.3);
  particles.insert(particles.end(), second.begin(), second.end());
  const ParticleAnalysis an = analyze_particles(particles, sym, PoseBallMetric(), {0.01, 0.1});
  // The main cluster, then the other mode — split between the sectors of I and Rz(π), which are
  // equally far (90°) from it.
  ASSERT_GE(an.clusters.size(), 2u);
  EXPECT_FALSE(an.symmetric);
  EXPECT_NEAR(an.clusters[0].weight, 0.7, 1e-9);
  double other_weight = 0.0;
  for (std::size_t c = 1; c < an.clusters.size(); ++c) {
    EXPECT_EQ(an.clusters[c].symmetry_element, -1);
    EXPECT_NEAR(an.clusters[c].symmetry_residual, 0.5 * kPi, 3 * kDeg);
    other_weight += an.clusters[c].weight;
  }
  EXPECT_NEAR(other_weight, 0.3, 1e-9);
  EXPECT_EQ(an.kept.size(), particles.size());
  EXPECT_FALSE(an.readiness.ready);
  // (The other mode straddles the boundary of two sectors, so folding may count it twice.)
  EXPECT_NE(an.readiness.reason.find("separate modes"), std::string::npos) << an.readiness.reason;
  // The same second cluster rotated by π about z is a twin: dropped.
  for (std::size_t i = 2000; i < particles.size(); ++i)
    particles[i].pose.rotation =
        particles[i].pose.rotation * Quat(Eigen::AngleAxisd(0.5 * kPi, Vec3::UnitZ()));
  const ParticleAnalysis twin = analyze_particles(particles, sym, PoseBallMetric(), {0.01, 0.1});
  EXPECT_TRUE(twin.symmetric);
  EXPECT_EQ(twin.clusters[1].symmetry_element, 3);
  EXPECT_EQ(twin.kept.size(), 2000u);
  EXPECT_TRUE(twin.readiness.ready) << twin.readiness.reason;
}

// Readiness thresholds: the second orientation axis decides, not the first.
TEST(ParticleAnalysis, ReadinessUsesTheSecondOrientationAxis) {
  Rng rng(13);
  const Pose centre(Quat::Identity(), Vec3(-0.3, 0, 0));
  auto run = [&](const Vec3& rot_std) {
    const auto particles =
        gaussian_cloud(rng, 8000, centre, Vec3(0.006, 0.003, 0.001), rot_std, Mat3::Identity());
    return analyze_particles(particles, identity_only(), PoseBallMetric(), {0.05, 1.5});
  };
  const ParticleAnalysis wide_first = run(Vec3(30, 3, 1) * kDeg);  // first > 20°, second 3°
  EXPECT_TRUE(wide_first.readiness.ready) << wide_first.readiness.reason;
  EXPECT_NEAR(wide_first.readiness.second_orientation_std, 3 * kDeg, 0.3 * kDeg);
  const ParticleAnalysis wide_second = run(Vec3(30, 8, 1) * kDeg);  // second 8° >= 5°
  EXPECT_FALSE(wide_second.readiness.ready);
  EXPECT_NE(wide_second.readiness.reason.find("second axis"), std::string::npos);
  AnalysisParams loose;
  loose.readiness.max_second_orientation_std = 10 * kDeg;
  const auto particles = gaussian_cloud(rng, 8000, centre, Vec3(0.006, 0.003, 0.001),
                                        Vec3(30, 8, 1) * kDeg, Mat3::Identity());
  EXPECT_TRUE(analyze_particles(particles, identity_only(), PoseBallMetric(), {0.05, 1.5}, loose)
                  .readiness.ready);
}

// A sphere: every orientation axis is discarded; only the position decides.
TEST(ParticleAnalysis, SphereIgnoresOrientation) {
  Rng rng(2);
  Symmetry sym;
  sym.isotropic = true;
  const PoseBallMetric metric(sym, true);
  std::vector<Particle> particles;
  for (int i = 0; i < 3000; ++i) {
    Particle p;
    p.pose = Pose(Quat::Identity(),
                  Vec3(-0.3, 0, 0) + gaussian(rng, Vec3::Constant(0.003), Mat3::Identity()));
    p.weight = 1.0 / 3000;
    particles.push_back(p);
  }
  const ParticleAnalysis an = analyze_particles(particles, sym, metric, {0.01, 0.1});
  EXPECT_EQ(an.clusters.size(), 1u);
  EXPECT_TRUE(an.spread.orientation_discarded[0] && an.spread.orientation_discarded[1] &&
              an.spread.orientation_discarded[2]);
  EXPECT_EQ(an.orientation_covariance.norm(), 0.0);
  EXPECT_TRUE(an.readiness.ready) << an.readiness.reason;
  EXPECT_NE(an.readiness.reason.find("orientation not constrained"), std::string::npos);
}

// The modes are the components of the neighbourhood graph: a chain linked only link by link is
// one mode, each blob is one (its lighter particles attach to its heavy ones), a particle far
// from all others is alone; the partition does not depend on the thread count.
TEST(ParticleAnalysis, ModesAreTheGraphComponentsForAnyThreadCount) {
  Rng rng(9);
  std::vector<Particle> particles;
  std::vector<int> truth;  // expected mode of each particle
  auto add = [&](const Pose& pose, double weight, std::uint32_t ball, int mode) {
    Particle p;
    p.pose = pose;
    p.weight = weight;
    p.ball = ball;
    particles.push_back(p);
    truth.push_back(mode);
  };
  // Link distance: 4 x (1 cm, 0.1 rad). A chain of 30 heavy particles 3 cm apart.
  for (int k = 0; k < 30; ++k) add(Pose(Quat::Identity(), Vec3(1.0 + 0.03 * k, 0, 0)), 10.0, 0, 0);
  // Three blobs of 100 (std 2 mm, 1 deg): 20 heavy, 80 light, in interleaved order.
  const Vec3 centres[3] = {Vec3(0, 0, 0), Vec3(0, 0.5, 0), Vec3(0, 0, 0.5)};
  for (int k = 0; k < 100; ++k)
    for (int b = 0; b < 3; ++b)
      add(Pose(exp_so3(gaussian(rng, Vec3::Constant(kDeg), Mat3::Identity())),
               centres[b] + gaussian(rng, Vec3::Constant(0.002), Mat3::Identity())),
          k < 20 ? 1.0 : 0.1, static_cast<std::uint32_t>(1 + b), 1 + b);
  // Five light particles far from everything.
  for (int k = 0; k < 5; ++k)
    add(Pose(Quat::Identity(), Vec3(-1.0, 0.5 * k, 0)), 0.05, static_cast<std::uint32_t>(9 + k),
        4 + k);
  double total = 0.0;
  for (const Particle& p : particles) total += p.weight;
  for (Particle& p : particles) p.weight /= total;

  AnalysisParams params;
  params.max_linked_particles = 90;  // the chain and the blobs' heavy particles
  std::vector<int> first;
  for (unsigned threads : {1u, 2u, 3u}) {
    params.threads = threads;
    const ParticleAnalysis an =
        analyze_particles(particles, identity_only(), PoseBallMetric(), {0.01, 0.1}, params);
    ASSERT_EQ(an.cluster_of.size(), particles.size());
    ASSERT_EQ(an.clusters.size(), 9u);
    // Same mode <=> same cluster.
    for (std::size_t i = 0; i < particles.size(); i += 7)
      for (std::size_t j = 0; j < particles.size(); ++j)
        ASSERT_EQ(truth[i] == truth[j], an.cluster_of[i] == an.cluster_of[j]) << i << " " << j;
    EXPECT_EQ(an.clusters[0].size, 30u);  // the chain: 300 of 342.25 weight units
    EXPECT_NEAR(an.clusters[0].weight, 300.0 / total, 1e-12);
    for (int c = 1; c < 4; ++c) EXPECT_EQ(an.clusters[c].size, 100u);
    for (int c = 4; c < 9; ++c) EXPECT_EQ(an.clusters[c].size, 1u);
    if (first.empty()) first = an.cluster_of;
    EXPECT_EQ(an.cluster_of, first) << threads << " threads";
  }
}

TEST(ParticleAnalysis, RejectsBadInput) {
  EXPECT_THROW(analyze_particles({}, identity_only(), PoseBallMetric(), {0.01, 0.1}),
               std::invalid_argument);
  AnalysisParams p;
  p.link_radius = 0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = {};
  p.min_cluster_weight = 1.0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  std::vector<Particle> zero(2);  // weights 0
  EXPECT_THROW(analyze_particles(zero, identity_only(), PoseBallMetric(), {0.01, 0.1}),
               std::invalid_argument);
}

}  // namespace
}  // namespace ugrasp::estimate
