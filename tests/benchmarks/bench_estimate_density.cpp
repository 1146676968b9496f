// Statistical sweeps of the pose-distribution stage that are too slow for the unit tests
// (docs/estimate.md "Density, fit and scene"): not a Google Benchmark, a table printer.
//
//   ugrasp_bench_estimate_density density [trials]   box clouds of 20 ... 100 000 points
//   ugrasp_bench_estimate_density fit [trials]       false alarms and the two failure cases
//   ugrasp_bench_estimate_density scene [trials]     box on a table, 40 % table points
//
// Environment: UGRASP_MIN_ESS (ScalingSeriesParams::min_effective_particles), UGRASP_MAX_POINTS
// (ThinningOptions::max_points) override the defaults, for before/after comparisons.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "../estimate/estimate_test_util.hpp"
#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/shape/box.hpp"
#include "ugrasp/shape/sphere.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace {

using namespace ugrasp;
using namespace ugrasp::estimate;
using testing::kEye;

EstimateOptions defaults(std::uint64_t seed) {
  EstimateOptions opt;
  opt.series.seed = seed;
  if (const char* e = std::getenv("UGRASP_MIN_ESS"))
    opt.series.min_effective_particles = std::atof(e);
  if (const char* e = std::getenv("UGRASP_MAX_POINTS"))
    opt.thinning.max_points = static_cast<std::size_t>(std::atol(e));
  return opt;
}

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void density(int trials) {
  const Box box(0.055, 0.035, 0.085);
  std::printf(
      "points | best within 1 cm/10 deg | truth within 2 sigma | median best mm / deg | "
      "median orient. std deg | particles | final tau | s/estimate\n");
  for (std::size_t m : {8u, 20u, 100u, 1000u, 10000u, 100000u}) {
    int best_ok = 0, inside = 0;
    std::vector<double> ep, er, os, n, tau;
    double secs = 0.0;
    for (int t = 0; t < trials; ++t) {
      Rng rng(500 + static_cast<std::uint64_t>(t));
      const Pose truth = testing::random_pose_in_front(rng);
      synth::SynthOptions o;
      o.points = m;
      o.sigma = 0.005;
      o.seed = 900 + static_cast<std::uint64_t>(t);
      const auto cloud = synth::make_synthetic_cloud(box, truth, kEye, o);
      const double t0 = now();
      const PoseEstimate est = estimate_pose(box, cloud.points, kEye, defaults(11 + t));
      secs += now() - t0;
      const auto c = testing::check_truth(est, truth, box.symmetry());
      best_ok += c.best_within(0.01, 10 * kPi / 180) ? 1 : 0;
      inside += c.within_two_sigma() ? 1 : 0;
      ep.push_back(1e3 * c.best_position_error);
      er.push_back(c.best_rotation_error * 180 / kPi);
      os.push_back(est.analysis.spread.orientation_std.x() * 180 / kPi);
      n.push_back(static_cast<double>(est.series.particles.size()));
      tau.push_back(est.series.final_temperature);
    }
    auto med = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    std::printf("%6zu | %d/%d | %d/%d | %.1f / %.1f | %.2f | %.0f | %.3g | %.3f\n", m, best_ok,
                trials, inside, trials, med(ep), med(er), med(os), med(n), med(tau), secs / trials);
  }
}

template <Shape S, Shape T>
void fit_case(const char* label, const S& truth_shape, const T& model, double scale,
              std::size_t points, int trials) {
  int failed = 0, ready = 0;
  for (int t = 0; t < trials; ++t) {
    Rng rng(700 + static_cast<std::uint64_t>(t));
    const Pose truth = testing::random_pose_in_front(rng);
    synth::SynthOptions o;
    o.points = points;
    o.outlier_fraction = points <= 30 ? 0.1 : 0.0;
    o.seed = 40 + static_cast<std::uint64_t>(t);
    auto cloud = synth::make_synthetic_cloud(truth_shape, truth, kEye, o);
    for (Vec3& p : cloud.points) p *= scale;
    const PoseEstimate est = estimate_pose(model, cloud.points, kEye * scale, defaults(3 + t));
    failed += est.fit.consistent ? 0 : 1;
    ready += est.analysis.readiness.ready ? 1 : 0;
  }
  std::printf("%-44s %6zu points: fit failed %d/%d, ready %d/%d\n", label, points, failed, trials,
              ready, trials);
}

void fit(int trials) {
  const Box box(0.055, 0.035, 0.085);
  const Sphere ball(0.02);
  for (std::size_t m : {20u, 200u, 2000u}) {
    fit_case("box cloud as the box (false alarms)", box, box, 1.0, m, trials);
    fit_case("box cloud x1000 as the box", box, box, 1000.0, m, trials);
    fit_case("ball cloud as the box", ball, box, 1.0, m, trials);
    fit_case("box cloud as the ball", box, ball, 1.0, m, trials);
  }
}

void scene(int trials) {
  const Box box(0.055, 0.035, 0.085);
  for (bool with_scene : {false, true}) {
    int covered = 0, best_ok = 0;
    double secs = 0.0;
    for (int t = 0; t < trials; ++t) {
      const auto sc = testing::table_scene(box, 18, 12, 300 + static_cast<std::uint64_t>(t));
      EstimateOptions opt = defaults(5 + t);
      if (with_scene) opt.scene.boxes = {sc.table};
      const double t0 = now();
      const PoseEstimate est = estimate_pose(box, sc.points, kEye, opt);
      secs += now() - t0;
      covered += testing::covered(est, sc.truth, box.symmetry()) ? 1 : 0;
      best_ok +=
          testing::check_truth(est, sc.truth, box.symmetry()).best_within(0.01, 10 * kPi / 180) ? 1
                                                                                                : 0;
    }
    std::printf(
        "box on a table, 18 + 12 table points, scene %s: truth covered %d/%d, best "
        "within 1 cm/10 deg %d/%d, %.3f s/estimate\n",
        with_scene ? "given" : "not given", covered, trials, best_ok, trials, secs / trials);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "density";
  const int trials = argc > 2 ? std::atoi(argv[2]) : 10;
  if (mode == "density") density(trials);
  if (mode == "fit") fit(trials);
  if (mode == "scene") scene(trials);
  return 0;
}
