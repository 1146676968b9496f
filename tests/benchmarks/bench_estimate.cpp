// The pose-distribution stage on the paper's four cases (§5.3, Fig. 3, 13, 16, 18: box 20
// points, cylinder 18, ball 9, horse mesh 13), Appendix A parameters and the default particle
// caps, all cores (threads = 0): wall time per estimate, median of 5 repetitions
// (--benchmark_repetitions is preset). Counters: potential evaluations per estimate, final
// particles, whether a cap was hit.
//
// BM_Likelihood: the trimmed potential of Eq. (6) for one pose, single thread; items = point
// evaluations (transform + closest visible point + residual + trimming), so items_per_second is
// the likelihood throughput in point-evaluations per second.
#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <variant>
#include <vector>

#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/io/shape_spec.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace {

using namespace ugrasp;
using namespace ugrasp::estimate;

const Vec3 kEye(-0.0564, 0.0, 0.34685);  // iCub v2 cyclopean eye, root frame

struct Case {
  const char* object;
  std::size_t points;
};
const Case kCases[] = {{"box", 20}, {"glue_stick", 18}, {"ball", 9}, {"horse", 13}};

const AnyShape& shape_of(const std::string& name) {
  static std::map<std::string, AnyShape> cache;  // node-based: references stay valid
  auto it = cache.find(name);
  if (it == cache.end())
    it = cache
             .emplace(name,
                      io::load_shape(std::string(UGRASP_DATA_DIR) + "/objects/" + name + ".yaml"))
             .first;
  return it->second;
}

// A fixed scene per case: the object 0.35 m in front of and below the eye, a fixed orientation,
// σ = 5 mm, 10 % outliers.
std::vector<Vec3> cloud_of(const Case& c) {
  const Pose truth(Quat(Eigen::AngleAxisd(0.8, Vec3(0.3, -0.5, 0.8).normalized())),
                   kEye + 0.35 * Vec3(-1.0, 0.1, -0.9).normalized());
  synth::SynthOptions o;
  o.points = c.points;
  o.outlier_fraction = 0.1;
  o.seed = 2014;
  return std::visit(
      [&](const auto& s) { return synth::make_synthetic_cloud(s, truth, kEye, o).points; },
      shape_of(c.object));
}

void BM_Estimate(benchmark::State& state) {
  const Case& c = kCases[state.range(0)];
  const std::vector<Vec3> cloud = cloud_of(c);
  state.SetLabel(std::string(c.object) + " " + std::to_string(c.points) + " points");
  EstimateOptions opt;
  opt.series.seed = 1;
  std::size_t evaluations = 0, particles = 0;
  bool capped = false;
  for (auto _ : state) {
    const PoseEstimate est = std::visit(
        [&](const auto& s) { return estimate_pose(s, cloud, kEye, opt); }, shape_of(c.object));
    evaluations = est.series.potential_evaluations;
    particles = est.series.particles.size();
    capped = est.series.cap_hit;
    benchmark::DoNotOptimize(est.analysis.mean);
  }
  state.counters["evaluations"] = static_cast<double>(evaluations);
  state.counters["final_particles"] = static_cast<double>(particles);
  state.counters["cap_hit"] = capped ? 1.0 : 0.0;
}
BENCHMARK(BM_Estimate)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_Likelihood(benchmark::State& state) {
  const Case& c = kCases[state.range(0)];
  const std::vector<Vec3> cloud = cloud_of(c);
  state.SetLabel(std::string(c.object) + " " + std::to_string(c.points) + " points");
  std::visit(
      [&](const auto& s) {
        const PointCloudLikelihood lik(s, cloud, kEye);
        // Random orientations, positions within 2 cm of the cloud's barycentre.
        Rng rng(3);
        std::vector<Pose> poses;
        const Vec3 centre = barycentre_pose(cloud).translation;
        for (int i = 0; i < 1024; ++i)
          poses.emplace_back(rng.rotation(), centre + PoseBallMetric::uniform_in_ball(rng, 0.02));
        std::size_t k = 0;
        for (auto _ : state) benchmark::DoNotOptimize(lik.potential(poses[k++ & 1023]));
        state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                                static_cast<std::int64_t>(cloud.size()));
      },
      shape_of(c.object));
}
BENCHMARK(BM_Likelihood)->DenseRange(0, 3)->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();
