// Algorithm 2: the schedule, the Even Density Cover, the weights, determinism across thread
// counts, the particle cap, and convergence on a sphere.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "estimate_test_util.hpp"
#include "ugrasp/estimate/scaling_series.hpp"
#include "ugrasp/shape/box.hpp"
#include "ugrasp/shape/cylinder.hpp"
#include "ugrasp/shape/sphere.hpp"
#include "ugrasp/shape/triangle_mesh.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp::estimate {

// Explicit instantiation of the Scaling Series entry point for every shipped shape.
template ScalingSeriesResult scaling_series(const PointCloudLikelihood<Sphere>&,
                                            const ScalingSeriesParams&, const ProgressFunction&);
template ScalingSeriesResult scaling_series(const PointCloudLikelihood<Cylinder>&,
                                            const ScalingSeriesParams&, const ProgressFunction&);
template ScalingSeriesResult scaling_series(const PointCloudLikelihood<Box>&,
                                            const ScalingSeriesParams&, const ProgressFunction&);
template ScalingSeriesResult scaling_series(const PointCloudLikelihood<TriangleMesh>&,
                                            const ScalingSeriesParams&, const ProgressFunction&);

namespace {

using testing::kEye;

std::vector<Vec3> box_cloud(const Box& box, const Pose& truth, std::uint64_t seed, double sigma,
                            double outliers = 0.1) {
  synth::SynthOptions o;
  o.points = 20;
  o.sigma = sigma;
  o.outlier_fraction = outliers;
  o.seed = seed;
  return synth::make_synthetic_cloud(box, truth, kEye, o).points;
}

ScalingSeriesParams small_params() {
  ScalingSeriesParams p;
  p.max_particles = 1500;
  p.max_final_particles = 4000;
  p.seed = 42;
  return p;
}

// Weights >= 0, sum to 1, sorted; best = heaviest; log-likelihood = −½ potential.
TEST(ScalingSeries, WeightsAreNormalisedAndSorted) {
  const Box box(0.055, 0.035, 0.085);
  Rng rng(2);
  const Pose truth = testing::random_pose_in_front(rng);
  const PointCloudLikelihood lik(box, box_cloud(box, truth, 3, 0.005), kEye);
  const ScalingSeriesResult r = scaling_series(lik, small_params());
  ASSERT_FALSE(r.particles.empty());
  double sum = 0.0;
  for (std::size_t i = 0; i < r.particles.size(); ++i) {
    const Particle& p = r.particles[i];
    ASSERT_GE(p.weight, 0.0);
    sum += p.weight;
    if (i > 0) {
      ASSERT_LE(p.weight, r.particles[i - 1].weight);
    }
    ASSERT_LT(p.ball, r.support_centres.size());
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_EQ(r.best.weight, r.particles.front().weight);
  for (int i = 0; i < 20; ++i) {
    const Particle& p = r.particles[static_cast<std::size_t>(i) * r.particles.size() / 20];
    EXPECT_DOUBLE_EQ(p.log_likelihood, lik.log_likelihood(p.pose));
  }
  // Weights at the final τ (1 unless adaptive tempering raised it): w_i ∝ exp(ll_i / τ).
  const Particle& a = r.particles.front();
  const Particle& b = r.particles[r.particles.size() / 3];
  EXPECT_GE(r.final_temperature, 1.0);
  EXPECT_NEAR(std::log(b.weight / a.weight),
              (b.log_likelihood - a.log_likelihood) / r.final_temperature, 1e-9);
}

// Appendix A's schedule: δ_n = δ_0 zoom^n, τ_n = max(1, (δ_t,n / δ*_t)²), the final cover at
// τ = 1 on δ_N, δ_r/δ_t constant.
TEST(ScalingSeries, ScheduleFollowsAppendixA) {
  const Sphere ball(0.02);
  Rng rng(5);
  const Pose truth(Quat::Identity(), Vec3(-0.35, 0.02, 0.05));
  synth::SynthOptions o;
  o.points = 9;
  o.seed = 4;
  const PointCloudLikelihood lik(ball, synth::make_synthetic_cloud(ball, truth, kEye, o).points,
                                 kEye);
  ScalingSeriesParams p = small_params();
  p.min_effective_particles = 0.0;  // the paper's schedule exactly (no adaptive tempering)
  const ScalingSeriesResult r = scaling_series(lik, p);
  ASSERT_EQ(r.trace.size(), 36u);
  const double ratio0 = p.initial_rotation_radius / p.initial_translation_radius;
  for (int n = 1; n <= 35; ++n) {
    const IterationTrace& t = r.trace[static_cast<std::size_t>(n - 1)];
    EXPECT_EQ(t.iteration, n);
    const double dn = p.initial_translation_radius * std::pow(p.zoom, n);
    EXPECT_NEAR(t.radius.translation, dn, 1e-12);
    EXPECT_NEAR(t.cover_radius.translation, dn / p.zoom, 1e-12);
    EXPECT_NEAR(t.radius.rotation / t.radius.translation, ratio0, 1e-9);
    EXPECT_NEAR(t.temperature, std::max(1.0, std::pow(dn / p.final_translation_radius, 2)),
                1e-9 * t.temperature);
  }
  EXPECT_DOUBLE_EQ(r.trace.front().temperature,
                   std::pow(p.initial_translation_radius * p.zoom / p.final_translation_radius, 2));
  EXPECT_EQ(r.trace.front().centres, 1u);  // V_0 is one ball
  EXPECT_EQ(r.trace.back().temperature, 1.0);
  EXPECT_NEAR(r.final_radius.translation, p.initial_translation_radius * std::pow(p.zoom, 35),
              1e-12);
  // δ_N ≈ 3.0 mm and 3.2° with the defaults (the rotational δ* = 0.1° is never reached).
  EXPECT_NEAR(r.final_radius.translation, 0.00304, 0.00001);
  EXPECT_NEAR(r.final_radius.rotation * 180 / kPi, 3.16, 0.01);
  EXPECT_NEAR(r.trace[34].temperature, 3.08, 0.01);
}

// The same seed gives bit-identical sets for 1, 2 and 4 threads.
TEST(ScalingSeries, BitIdenticalForAnyThreadCount) {
  const Cylinder cyl(0.014, 0.1);
  Rng rng(7);
  const Pose truth = testing::random_pose_in_front(rng);
  synth::SynthOptions o;
  o.points = 18;
  o.outlier_fraction = 0.1;
  o.seed = 77;
  const PointCloudLikelihood lik(cyl, synth::make_synthetic_cloud(cyl, truth, kEye, o).points,
                                 kEye);
  ScalingSeriesParams p = small_params();
  std::vector<ScalingSeriesResult> runs;
  for (unsigned threads : {1u, 2u, 4u}) {
    p.threads = threads;
    runs.push_back(scaling_series(lik, p));
  }
  for (std::size_t k = 1; k < runs.size(); ++k) {
    ASSERT_EQ(runs[k].particles.size(), runs[0].particles.size());
    for (std::size_t i = 0; i < runs[0].particles.size(); ++i) {
      const Particle &a = runs[0].particles[i], &b = runs[k].particles[i];
      ASSERT_EQ(a.pose.translation, b.pose.translation) << i;
      ASSERT_EQ(a.pose.rotation.coeffs(), b.pose.rotation.coeffs()) << i;
      ASSERT_EQ(a.weight, b.weight) << i;
      ASSERT_EQ(a.log_likelihood, b.log_likelihood) << i;
      ASSERT_EQ(a.ball, b.ball) << i;
    }
    for (std::size_t n = 0; n < runs[0].trace.size(); ++n) {
      EXPECT_EQ(runs[k].trace[n].particles, runs[0].trace[n].particles);
      EXPECT_EQ(runs[k].trace[n].survivors, runs[0].trace[n].survivors);
    }
  }
  // A different seed gives a different set.
  p.seed = 43;
  const ScalingSeriesResult other = scaling_series(lik, p);
  EXPECT_NE(other.best.pose.translation, runs[0].best.pose.translation);
}

// Even Density Cover: about M draws per unit ball volume everywhere in the union, including
// where balls overlap (rotation folded away so the volumes are plain 3-balls).
TEST(ScalingSeries, EvenDensityCoverHasEvenDensity) {
  Symmetry iso;
  iso.isotropic = true;
  const PoseBallMetric metric(iso, true);
  const double r = 0.01;
  // Three balls: A and B overlap (centres 0.8 r apart), C is alone.
  const std::vector<Pose> centres{Pose(Quat::Identity(), Vec3(0, 0, 0)),
                                  Pose(Quat::Identity(), Vec3(0.8 * r, 0, 0)),
                                  Pose(Quat::Identity(), Vec3(0, 0.1, 0))};
  const int m = 60000;
  std::vector<std::uint32_t> parent;
  const std::vector<Pose> draws =
      detail::even_density_cover(metric, centres, {r, 0.0}, m, 0, 11, 2, &parent);
  ASSERT_EQ(parent.size(), draws.size());
  // Volume of the union A ∪ B: two balls minus the lens of height r − d/2 on each side.
  const double d = 0.8 * r, h = r - 0.5 * d;
  const double ball = 4.0 / 3.0 * kPi * r * r * r;
  const double lens = 2.0 * kPi * h * h * (3.0 * r - h) / 3.0;
  std::size_t in_ab = 0, in_c = 0, in_lens = 0;
  for (std::size_t i = 0; i < draws.size(); ++i) {
    const Vec3& t = draws[i].translation;
    const bool a = t.norm() <= r, b = (t - centres[1].translation).norm() <= r;
    ASSERT_TRUE(a || b || (t - centres[2].translation).norm() <= r);
    if (parent[i] == 2) {
      ++in_c;
    } else {
      ++in_ab;
    }
    if (a && b) {
      ++in_lens;
      ASSERT_EQ(parent[i], 0u);  // the overlap belongs to the earlier ball only
    }
  }
  const double density_c = in_c / ball;
  EXPECT_NEAR(in_c, m, 1);                                          // a lone ball keeps every draw
  EXPECT_NEAR(in_ab / (2.0 * ball - lens) / density_c, 1.0, 0.02);  // the union: same density
  EXPECT_NEAR(in_lens / lens / density_c, 1.0, 0.03);               // the overlap: same density
  // Same result with one thread.
  EXPECT_EQ(detail::even_density_cover(metric, centres, {r, 0.0}, 50, 0, 11, 1).size(),
            detail::even_density_cover(metric, centres, {r, 0.0}, 50, 0, 11, 3).size());
}

// A 20-point cloud of the box (synthetic, seed `cloud_seed`) and caps of 300 / 500: a run that
// hits the cap early.
PointCloudLikelihood<Box> tight_cap_box(std::uint64_t cloud_seed) {
  static const Box box(0.055, 0.035, 0.085);
  Rng rng(12);
  const Pose truth = testing::random_pose_in_front(rng);
  return PointCloudLikelihood(box, box_cloud(box, truth, cloud_seed, 0.005), kEye);
}

ScalingSeriesParams tight_cap_params() {
  ScalingSeriesParams p = small_params();
  p.max_particles = 300;
  p.max_final_particles = 500;
  return p;
}

TEST(ScalingSeries, CapIsReportedAndRespected) {
  const PointCloudLikelihood lik = tight_cap_box(5);
  ScalingSeriesParams p = tight_cap_params();
  const ScalingSeriesResult r = scaling_series(lik, p);
  EXPECT_TRUE(r.cap_hit);
  bool some_capped = false;
  for (const IterationTrace& t : r.trace) {
    EXPECT_LE(t.particles, t.iteration == 36 ? 500u : 300u);
    some_capped = some_capped || t.capped;
  }
  EXPECT_TRUE(some_capped);
  EXPECT_LE(r.particles.size(), 500u);
  // Generous caps are not hit with few iterations.
  p.iterations = 4;
  p.max_particles = p.max_final_particles = 1000000;
  EXPECT_FALSE(scaling_series(lik, p).cap_hit);
}

// The held zoom: after a capped iteration whose weights are still flat (ESS ≥ 0.3 of the
// particles) the radius stays, otherwise it shrinks by the zoom; τ follows the paper's schedule
// either way. A fraction of 1 (the default) gives the paper's radii exactly.
TEST(ScalingSeries, ZoomIsHeldOnlyAfterCappedFlatIterations) {
  const PointCloudLikelihood lik = tight_cap_box(5);
  ScalingSeriesParams p = tight_cap_params();
  p.hold_zoom_ess_fraction = 0.3;
  p.min_effective_particles = 0.0;  // τ exactly the paper's schedule
  const ScalingSeriesResult r = scaling_series(lik, p);
  int holds = 0;
  for (std::size_t n = 0; n + 1 < r.trace.size(); ++n) {
    const IterationTrace& t = r.trace[n];
    const double dn = p.initial_translation_radius * std::pow(p.zoom, t.iteration);
    EXPECT_NEAR(t.temperature, std::max(1.0, std::pow(dn / p.final_translation_radius, 2)),
                1e-9 * t.temperature);
    const bool flat =
        t.effective_sample_size >= p.hold_zoom_ess_fraction * static_cast<double>(t.particles);
    EXPECT_EQ(t.held, t.capped && flat) << "iteration " << t.iteration;
    const double expected =
        t.held ? t.cover_radius.translation : t.cover_radius.translation * p.zoom;
    EXPECT_NEAR(t.radius.translation, expected, 1e-12) << "iteration " << t.iteration;
    EXPECT_NEAR(r.trace[n + 1].cover_radius.translation, t.radius.translation, 1e-15);
    holds += t.held ? 1 : 0;
  }
  EXPECT_GT(holds, 0);  // flat weights under a cap of 300
  EXPECT_EQ(holds, r.zoom_holds);
  EXPECT_NEAR(r.final_radius.translation,
              p.initial_translation_radius * std::pow(p.zoom, 35 - holds), 1e-12);

  p.hold_zoom_ess_fraction = ScalingSeriesParams{}.hold_zoom_ess_fraction;  // 1: the paper's
  EXPECT_EQ(p.hold_zoom_ess_fraction, 1.0);
  const ScalingSeriesResult fixed = scaling_series(lik, p);
  EXPECT_EQ(fixed.zoom_holds, 0);
  EXPECT_NEAR(fixed.final_radius.translation, p.initial_translation_radius * std::pow(p.zoom, 35),
              1e-12);
}

// Under a tight cap Prune keeps at most max_particles / capped_draws_per_survivor survivors
// when the next cover would exceed the cap, so a capped cover gives each ball ≥ 2 particles on
// average; 1 (the reference's |X̄| draws) never limits.
TEST(ScalingSeries, CappedRunsLimitTheSurvivors) {
  const PointCloudLikelihood lik = tight_cap_box(8);
  ScalingSeriesParams p = tight_cap_params();
  const ScalingSeriesResult r = scaling_series(lik, p);
  int limited = 0;
  for (std::size_t n = 0; n + 1 < r.trace.size(); ++n) {
    const IterationTrace& t = r.trace[n];
    if (!t.survivors_limited) continue;
    ++limited;
    EXPECT_LE(t.survivors, 150u) << "iteration " << t.iteration;
    if (r.trace[n + 1].capped) {
      EXPECT_GE(static_cast<double>(r.trace[n + 1].particles) /
                    static_cast<double>(r.trace[n + 1].centres),
                1.5)
          << "iteration " << t.iteration + 1;
    }
  }
  EXPECT_GT(limited, 0);
  p.capped_draws_per_survivor = 1.0;
  for (const IterationTrace& t : scaling_series(lik, p).trace) EXPECT_FALSE(t.survivors_limited);
}

// Noise-free points of a sphere: the best particle is within 2 mm of the centre. With the
// rotation folded away the final set has 15 draws per 3.04 mm ball, about 1.2 mm apart.
TEST(ScalingSeries, FindsASphereFromNoiseFreePoints) {
  const Sphere ball(0.02);
  Rng rng(31);
  for (int trial = 0; trial < 3; ++trial) {
    const Pose truth = testing::random_pose_in_front(rng);
    synth::SynthOptions o;
    o.points = 9;
    o.sigma = 0.0;
    o.seed = 310 + trial;
    const PointCloudLikelihood lik(ball, synth::make_synthetic_cloud(ball, truth, kEye, o).points,
                                   kEye);
    const ScalingSeriesResult r = scaling_series(lik, small_params());
    EXPECT_LT((r.best.pose.translation - truth.translation).norm(), 0.002) << trial;
    EXPECT_EQ(r.fold, RotationFold::kIsotropic);
    for (const Particle& p : r.particles)
      ASSERT_EQ(p.pose.rotation.coeffs(), Quat::Identity().coeffs());
  }
}

TEST(ScalingSeries, RejectsInvalidParameters) {
  auto bad = [](auto mutate) {
    ScalingSeriesParams p;
    mutate(p);
    return p;
  };
  EXPECT_THROW(validate(bad([](auto& p) { p.iterations = 0; })), std::invalid_argument);
  EXPECT_THROW(validate(bad([](auto& p) { p.per_neighborhood = 0; })), std::invalid_argument);
  EXPECT_THROW(validate(bad([](auto& p) { p.zoom = 1.0; })), std::invalid_argument);
  EXPECT_THROW(validate(bad([](auto& p) { p.capped_draws_per_survivor = 0.5; })),
               std::invalid_argument);
  EXPECT_THROW(validate(bad([](auto& p) { p.hold_zoom_ess_fraction = -0.1; })),
               std::invalid_argument);
  EXPECT_THROW(validate(bad([](auto& p) { p.hold_zoom_ess_fraction = 1.5; })),
               std::invalid_argument);
  EXPECT_THROW(validate(bad([](auto& p) { p.initial_rotation_radius = 4.0; })),
               std::invalid_argument);
  EXPECT_THROW(validate(bad([](auto& p) { p.final_translation_radius = 0.0; })),
               std::invalid_argument);
  EXPECT_THROW(validate(bad([](auto& p) { p.max_particles = 0; })), std::invalid_argument);
  EXPECT_THROW(validate(bad([](auto& p) { p.max_redraws = -1; })), std::invalid_argument);
  EXPECT_NO_THROW(validate(ScalingSeriesParams{}));
}

}  // namespace
}  // namespace ugrasp::estimate
