// Accuracy and calibration on synthetic clouds of the four objects of data/objects/ (issue 3):
// 20 points, σ = 5 mm, 10 % outliers, random poses 0.3–0.4 m in front of an iCub-like eye,
// default parameters (Appendix A schedule, docs/estimate.md caps).
//  - support: some particle within 1 cm and 10° of the truth, modulo symmetry;
//  - the best particle's median position error;
//  - calibration: the fraction of true positions inside the kept cluster's 1σ and 2σ position
//    ellipsoids, over all 52 trials.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "estimate_test_util.hpp"
#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/shape/symmetry.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp::estimate {
namespace {

using testing::kEye;
// Trials per object: 14 for the primitives and 10 for the horse (the most expensive), 52 in all
// for the calibration.
int trials_for(const std::string& name) { return name == "horse" ? 10 : 14; }

// The 3D ellipsoids holding the probability of ±1σ and ±2σ in one dimension (68.27 % and
// 95.45 %): Mahalanobis radius √(χ²₃ quantile). A calibrated Gaussian estimate puts the truth
// inside them that often. (Mahalanobis ≤ 1 and ≤ 2 hold only 19.9 % and 73.9 % in 3D; both
// are printed.)
constexpr double kOneSigma3d = 1.8785;
constexpr double kTwoSigma3d = 2.7955;

struct Trial {
  bool supported = false;
  double best_error = 0.0;        // m
  double mahalanobis = 0.0;       // of the true position, kept cluster
  double nearest_rotation = 0.0;  // rad, among particles within 1 cm
};

struct ObjectResult {
  std::vector<Trial> trials;
  double support_rate() const {
    return std::count_if(trials.begin(), trials.end(), [](const Trial& t) { return t.supported; }) /
           static_cast<double>(trials.size());
  }
  double median_best_error() const {
    std::vector<double> e;
    for (const Trial& t : trials) e.push_back(t.best_error);
    std::sort(e.begin(), e.end());
    return e[e.size() / 2];
  }
};

// `hold_zoom` is ScalingSeriesParams::hold_zoom_ess_fraction (1, the default: the paper's
// schedule).
const ObjectResult& run_object(const std::string& name, double hold_zoom = 1.0) {
  static std::map<std::pair<std::string, double>, ObjectResult> cache;
  const auto key = std::make_pair(name, hold_zoom);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  ObjectResult result;
  const AnyShape shape = testing::load_object(name);
  std::visit(
      [&](const auto& s) {
        Rng rng(std::hash<std::string>{}(name) % 1000 + 7);
        for (int t = 0; t < trials_for(name); ++t) {
          const Pose truth = testing::random_pose_in_front(rng);
          synth::SynthOptions o;
          o.points = 20;
          o.sigma = 0.005;
          o.outlier_fraction = 0.1;
          o.seed = 1000 + static_cast<std::uint64_t>(t);
          const auto cloud = synth::make_synthetic_cloud(s, truth, kEye, o);
          EstimateOptions opt;
          opt.series.seed = 77 + static_cast<std::uint64_t>(t);
          opt.series.hold_zoom_ess_fraction = hold_zoom;
          const PoseEstimate est = estimate_pose(s, cloud.points, kEye, opt);
          Trial tr;
          tr.nearest_rotation = kPi;
          for (const Particle& p : est.series.particles) {
            const double dp = (p.pose.translation - truth.translation).norm();
            const double dr =
                rotation_error_modulo_symmetry(p.pose.rotation, truth.rotation, s.symmetry());
            if (dp <= 0.01) tr.nearest_rotation = std::min(tr.nearest_rotation, dr);
            if (dp <= 0.01 && dr <= 10.0 * kPi / 180.0) tr.supported = true;
          }
          tr.best_error = (est.series.best.pose.translation - truth.translation).norm();
          const Vec3 d = truth.translation - est.analysis.mean.translation;
          tr.mahalanobis = std::sqrt(d.dot(est.analysis.position_covariance.inverse() * d));
          result.trials.push_back(tr);
        }
      },
      shape);
  std::printf("%-10s hold %.1f: support %.0f %%, best-particle median error %.1f mm\n",
              name.c_str(), hold_zoom, 100.0 * result.support_rate(),
              1e3 * result.median_best_error());
  return cache.emplace(key, std::move(result)).first->second;
}

TEST(Accuracy, Ball) {
  const ObjectResult& r = run_object("ball");
  EXPECT_GE(r.support_rate(), 0.9);
  EXPECT_LE(r.median_best_error(), 0.01);
}

TEST(Accuracy, Box) {
  const ObjectResult& r = run_object("box");
  EXPECT_GE(r.support_rate(), 0.9);
  EXPECT_LE(r.median_best_error(), 0.01);
}

TEST(Accuracy, GlueStick) {
  const ObjectResult& r = run_object("glue_stick");
  EXPECT_GE(r.support_rate(), 0.9);
  EXPECT_LE(r.median_best_error(), 0.01);
}

// The horse (152 triangles, 70 × 20 × 51 mm): its posterior is broad in orientation (the
// normal-only visibility of Eq. 4 lets many facets of a small non-convex mesh explain a point),
// the hardest case for the capped cover (docs/estimate.md: support 52 % before the
// capped_draws_per_survivor rule, 90 % with it over 100 validation poses).
TEST(Accuracy, Horse) {
  const ObjectResult& r = run_object("horse");
  EXPECT_GE(r.support_rate(), 0.9);
  EXPECT_LE(r.median_best_error(), 0.01);
  std::vector<double> nearest;
  for (const Trial& t : r.trials) nearest.push_back(t.nearest_rotation * 180.0 / kPi);
  std::sort(nearest.begin(), nearest.end());
  std::printf(
      "horse: nearest rotation among particles within 1 cm: median %.1f deg, max %.1f deg\n",
      nearest[nearest.size() / 2], nearest.back());
}

// The held zoom (ScalingSeriesParams::hold_zoom_ess_fraction = 0.3) exists for posteriors like
// the horse's: on the same clouds and seeds it must not lose support and must keep the median
// error within 1 cm (docs/estimate.md: 90 % -> 95 % over 100 validation poses).
TEST(Accuracy, HorseWithHeldZoom) {
  const ObjectResult& fixed = run_object("horse");
  const ObjectResult& held = run_object("horse", 0.3);
  EXPECT_GE(held.support_rate(), fixed.support_rate());
  EXPECT_GE(held.support_rate(), 0.9);
  EXPECT_LE(held.median_best_error(), 0.01);
}

TEST(Calibration, TruePositionsInsideTheEllipsoids) {
  std::vector<double> m;
  for (const char* name : {"ball", "box", "glue_stick", "horse"})
    for (const Trial& t : run_object(name).trials) m.push_back(t.mahalanobis);
  ASSERT_GE(m.size(), 50u);
  auto fraction = [&](double radius) {
    return std::count_if(m.begin(), m.end(), [&](double x) { return x <= radius; }) /
           static_cast<double>(m.size());
  };
  std::printf(
      "calibration over %zu trials: inside 1-sigma %.0f %% (68 %% if calibrated), "
      "2-sigma %.0f %% (95 %%); Mahalanobis <= 1: %.0f %% (20 %%), <= 2: %.0f %% (74 %%)\n",
      m.size(), 100 * fraction(kOneSigma3d), 100 * fraction(kTwoSigma3d), 100 * fraction(1.0),
      100 * fraction(2.0));
  EXPECT_GE(fraction(kTwoSigma3d), 0.8);
}

}  // namespace
}  // namespace ugrasp::estimate
