// Issue 15, "outliers beyond the trimmed 20 %": the Gaussian–uniform mixture (likelihood.hpp,
// OutlierModel::kMixture) against the paper's 80 % trimming on two generators: `ugrasp synth`
// clouds (outliers uniform in the object's box grown by 3 cm) and table scenes (the outliers are
// segmentation leftovers clustered on the table plane around the object, testing::table_scene),
// which the mixture's prior was not chosen on. The fast tests count coverage on a few seeds;
// `OutlierSweep.DISABLED_Table` prints the table of docs/estimate.md "Outliers" (environment:
// UGRASP_OUTLIER_SEEDS, _LEVELS, _MODELS, _GENERATORS).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "estimate_test_util.hpp"
#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/shape/box.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp::estimate {
namespace {

using testing::kEye;
const Box kBox(0.055, 0.035, 0.085);
constexpr double kTenDegrees = 10.0 * kPi / 180.0;

struct Scene {
  Pose truth;
  std::vector<Vec3> points;
};

// 20 points, `fraction` of them outliers, as `ugrasp synth --points 20 --outliers F` makes them.
Scene synth_scene(double fraction, std::uint64_t seed) {
  Rng rng(7000 + seed);
  const Pose truth = testing::random_pose_in_front(rng);
  synth::SynthOptions o;
  o.points = 20;
  o.sigma = 0.005;
  o.outlier_fraction = fraction;
  o.seed = 100 + seed;
  return {truth, synth::make_synthetic_cloud(kBox, truth, kEye, o).points};
}

// 20 points, round(fraction·20) of them on the table around the box (not given as a prior).
Scene table_scene(double fraction, std::uint64_t seed) {
  const auto table = static_cast<std::size_t>(std::lround(fraction * 20.0));
  const auto sc = testing::table_scene(kBox, 20 - table, table, 8000 + seed);
  return {sc.truth, sc.points};
}

LikelihoodOptions mixture(double w) {
  LikelihoodOptions o;
  o.outlier_model = OutlierModel::kMixture;
  o.outlier_fraction = w;
  return o;
}

struct Counts {
  int trials = 0, covered = 0, best = 0;
};

Counts run(bool table, double fraction, const LikelihoodOptions& model, int first_seed, int seeds) {
  Counts c;
  for (int s = first_seed; s < first_seed + seeds; ++s) {
    const Scene sc = table ? table_scene(fraction, static_cast<std::uint64_t>(s))
                           : synth_scene(fraction, static_cast<std::uint64_t>(s));
    EstimateOptions opt;
    opt.likelihood = model;
    opt.series.seed = 31 + static_cast<std::uint64_t>(s);
    const PoseEstimate est = estimate_pose(kBox, sc.points, kEye, opt);
    if (std::getenv("UGRASP_OUTLIER_VERBOSE")) {
      const PointCloudLikelihood<Box> lik(kBox, sc.points, kEye, model);
      const auto t = testing::check_truth(est, sc.truth, kBox.symmetry());
      std::printf(
          "  seed %d: potential truth %.2f best %.2f (%.1f mm, %.1f deg), %zu particles, "
          "w_hat %.2f\n",
          s, lik.potential(sc.truth), lik.potential(est.series.best.pose),
          1e3 * t.best_position_error, t.best_rotation_error * 180 / kPi,
          est.series.particles.size(), est.outlier_fraction_estimate);
    }
    ++c.trials;
    c.covered += testing::covered(est, sc.truth, kBox.symmetry());
    c.best += testing::check_truth(est, sc.truth, kBox.symmetry()).best_within(0.01, kTenDegrees);
  }
  return c;
}

// Wilson score interval at 95 % (z = 1.96), in percent.
std::string wilson(int k, int n) {
  const double z = 1.96, p = double(k) / n, d = 1 + z * z / n;
  const double mid = (p + z * z / (2 * n)) / d;
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / d;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%3.0f %% [%2.0f, %3.0f]", 100 * p,
                100 * std::max(0.0, mid - half), 100 * std::min(1.0, mid + half));
  return buf;
}

std::vector<std::string> split(const std::string& s, char delimiter = ',') {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, delimiter);) out.push_back(item);
  return out;
}

std::string env(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

// φ(e) by hand (likelihood.hpp): λ = w/(1 − w)·(2π)^{3/2}σ³/V, φ(0) = 0, φ ≈ e near the
// surface, the cap 2 ln(1 + 1/λ) far away, and the annealed form at inflation s.
TEST(OutlierModel, MixtureTermsByHand) {
  // The box's +z face turned to the eye; points on it, 1.5 cm and 20 cm above it.
  const Vec3 at = kEye + Vec3(-0.35, 0.0, -0.2);
  const Pose truth(Quat::FromTwoVectors(Vec3::UnitZ(), (kEye - at).normalized()), at);
  std::vector<Vec3> points;
  for (double d : {0.0, 0.015, 0.2}) points.push_back(truth * Vec3(0.01, -0.005, 0.0425 + d));
  LikelihoodOptions o = mixture(0.3);
  o.outlier_radius = 0.1;
  const PointCloudLikelihood<Box> lik(kBox, points, kEye, o);
  const double sigma3 = 0.005 * 0.005 * 0.005;
  const double lambda =
      0.3 / 0.7 * std::pow(2 * kPi, 1.5) * sigma3 / (4.0 / 3.0 * kPi * 0.1 * 0.1 * 0.1);
  EXPECT_NEAR(lik.mixture_lambda(), lambda, 1e-15 * lambda + 1e-20);
  EXPECT_EQ(lik.kept_count(), 3u);  // every point counts
  const auto phi = [&](double e) {
    return 2 * std::log(1 + lambda) - 2 * std::log(std::exp(-e / 2) + lambda);
  };
  std::vector<double> e;
  lik.point_potentials(truth, e);
  EXPECT_NEAR(e[0], 0.0, 1e-9);
  EXPECT_NEAR(e[1], 9.0, 1e-6);  // 1.5 cm = 3 σ
  EXPECT_NEAR(lik.potential(truth), phi(e[0]) + phi(e[1]) + phi(e[2]), 1e-9);
  EXPECT_NEAR(lik.counted_potential(0.0), 0.0, 1e-12);
  EXPECT_NEAR(lik.counted_potential(1e-3), 1e-3, 1e-6);
  EXPECT_NEAR(lik.counted_potential(1e6), 2 * std::log1p(1 / lambda), 1e-9);
  EXPECT_NEAR(lik.mixture_crossover(), -2 * std::log(lambda), 1e-12);
  const double s = 40.0, ls = lambda * std::pow(s, 1.5);
  double annealed = 0.0;
  for (double ei : e)
    annealed += s * (2 * std::log(1 + ls) - 2 * std::log(std::exp(-ei / (2 * s)) + ls));
  EXPECT_NEAR(lik.potential(truth, s), annealed, 1e-9 * annealed);
  EXPECT_EQ(lik.potential(truth, 1.0), lik.potential(truth));
  // The trimmed model ignores the inflation.
  const PointCloudLikelihood<Box> trimmed(kBox, points, kEye);
  EXPECT_EQ(trimmed.potential(truth, s), trimmed.potential(truth));
}

TEST(OutlierModel, EmFractionAndFitPoints) {
  std::vector<double> e(12, 0.5);
  e.insert(e.end(), 8, 1e4);  // 8 of 20 far off
  EXPECT_NEAR(detail::estimate_outlier_fraction(e, 1e-4), 0.4, 1e-3);
  EXPECT_NEAR(detail::estimate_outlier_fraction(std::vector<double>(20, 0.5), 1e-4), 0.0, 1e-3);
  EXPECT_EQ(detail::fit_point_count(e, 16, std::numeric_limits<double>::infinity()), 16u);
  EXPECT_EQ(detail::fit_point_count(e, 20, 18.0), 12u);
  EXPECT_EQ(detail::fit_point_count(std::vector<double>(20, 1e4), 20, 18.0), 10u);  // half
}

TEST(OutlierModel, BadOptionsNameTheOption) {
  const std::vector<Vec3> points(5, Vec3(-0.3, 0, 0));
  for (double w : {0.0, 1.0, -0.1, std::nan("")}) {
    EstimateOptions o;
    o.likelihood = mixture(w);
    try {
      validate_estimate_input(points, kEye, o);
      ADD_FAILURE() << w;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("outlier-fraction"), std::string::npos) << e.what();
    }
    EXPECT_THROW(PointCloudLikelihood<Box>(kBox, points, kEye, o.likelihood),
                 std::invalid_argument);
  }
  for (double r : {0.0, -1.0, 101.0}) {
    EstimateOptions o;
    o.likelihood = mixture(0.3);
    o.likelihood.outlier_radius = r;
    try {
      validate_estimate_input(points, kEye, o);
      ADD_FAILURE() << r;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("outlier-radius"), std::string::npos) << e.what();
    }
  }
}

// Bit-identical particles for 1, 2 and 8 threads with the annealed mixture.
TEST(OutlierModel, MixtureIsThreadIndependent) {
  const Scene sc = synth_scene(0.4, 2);
  std::vector<ScalingSeriesResult> runs;
  for (unsigned threads : {1u, 2u, 8u}) {
    EstimateOptions opt;
    opt.likelihood = mixture(0.3);
    opt.series.iterations = 20;
    opt.series.seed = 4;
    opt.series.threads = threads;
    runs.push_back(estimate_pose(kBox, sc.points, kEye, opt).series);
  }
  for (std::size_t r = 1; r < runs.size(); ++r) {
    ASSERT_EQ(runs[r].particles.size(), runs[0].particles.size());
    for (std::size_t i = 0; i < runs[0].particles.size(); ++i) {
      EXPECT_EQ(runs[r].particles[i].pose.translation, runs[0].particles[i].pose.translation);
      EXPECT_EQ(runs[r].particles[i].pose.rotation.coeffs(),
                runs[0].particles[i].pose.rotation.coeffs());
      EXPECT_EQ(runs[r].particles[i].weight, runs[0].particles[i].weight);
      EXPECT_EQ(runs[r].particles[i].log_likelihood, runs[0].particles[i].log_likelihood);
    }
  }
}

// Table leftovers (the generator the mixture's prior was not chosen on), 40 % of 20 points:
// the mixture keeps the truth in the support more often than 80 % trimming. Seeds 0–5 of the
// sweep; measured: covered 2/6 vs 1/6, best particle within 1 cm/10° 1/6 vs 0/6 (20 seeds: 55 %
// vs 10 % covered).
TEST(OutlierModel, MixtureCoversTableLeftoversMoreOftenThanTrimming) {
  LikelihoodOptions m = mixture(0.5);
  m.outlier_radius = 0.05;
  const Counts mix = run(true, 0.4, m, 0, 6), trim = run(true, 0.4, LikelihoodOptions{}, 0, 6);
  std::printf(
      "40 %% table points: covered mixture %d/6, trimmed %d/6; best within 1 cm/10 deg "
      "%d/6, %d/6\n",
      mix.covered, trim.covered, mix.best, trim.best);
  EXPECT_GE(mix.covered, 2);
  EXPECT_LE(trim.covered, 1);
  EXPECT_GE(mix.best, 1);
}

// The sweep behind docs/estimate.md "Outliers" (about 0.15 s per estimate on 2 cores). It is a
// measurement that asserts nothing, so it is disabled: run it with --gtest_also_run_disabled_tests.
TEST(OutlierSweep, DISABLED_Table) {
  const int seeds = std::stoi(env("UGRASP_OUTLIER_SEEDS", "20"));
  const auto levels = split(env("UGRASP_OUTLIER_LEVELS", "0,0.1,0.3,0.4,0.5"));
  const auto models = split(env("UGRASP_OUTLIER_MODELS", "trimmed,mixture:0.5:0.05,trimmed:0.5"));
  const auto generators = split(env("UGRASP_OUTLIER_GENERATORS", "synth,table"));
  for (const std::string& g : generators) {
    for (const std::string& m : models) {
      // "trimmed[:keep_fraction]" or "mixture:w[:radius]".
      LikelihoodOptions model;
      const auto parts = split(m, ':');
      if (parts[0] == "mixture") model = mixture(std::stod(parts.at(1)));
      if (parts[0] == "mixture" && parts.size() > 2) model.outlier_radius = std::stod(parts[2]);
      if (parts[0] == "trimmed" && parts.size() > 1) model.keep_fraction = std::stod(parts[1]);
      for (const std::string& l : levels) {
        const Counts c = run(g == "table", std::stod(l), model, 0, seeds);
        std::printf("%-6s %-12s outliers %4.0f %%: covered %s  best within 1 cm/10 deg %s\n",
                    g.c_str(), m.c_str(), 100 * std::stod(l), wilson(c.covered, c.trials).c_str(),
                    wilson(c.best, c.trials).c_str());
        std::fflush(stdout);
      }
    }
  }
}

}  // namespace
}  // namespace ugrasp::estimate
