// Force closure (include/ugrasp/grasp/force_closure.hpp), single thread, default friction model
// (μ = 0.5, 8 cone edges) on a 6 × 8 × 10 cm box, λ = its bounding radius.
//
// BM_Evaluate/<n> and BM_Verdict/<n>: evaluate_force_closure (ε and volume with Qhull) and
// in_force_closure (the verdict alone) on one fixed grasp with n contacts, in force closure
// except n = 2 (an antipodal point pair, degenerate): a thumb on the −x face and fingers on the
// +x face, the fifth contact on the top face. BM_EvaluateSoftPair: the antipodal pair with soft
// fingers (in closure). BM_VerdictRandom/<n> and BM_EvaluateRandom/<n>: the mean over 256
// random grasps with n contacts on random faces (normals tilted by up to 0.3 rad on half of
// them, a quarter with soft fingers), closure or not, the mix the grasp simulation meets.
// Run with --benchmark_repetitions=5 --benchmark_report_aggregates_only=true for medians.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <vector>

#include "ugrasp/core/random.hpp"
#include "ugrasp/grasp/force_closure.hpp"

namespace {

using namespace ugrasp;
using namespace ugrasp::grasp;

constexpr double kA = 0.03, kB = 0.04, kC = 0.05;
const double kLambda = std::sqrt(kA * kA + kB * kB + kC * kC);

std::vector<ContactPoint> box_grasp(int n) {
  if (n == 2) return {{Vec3(-kA, 0.0, 0.01), Vec3(-1, 0, 0)}, {Vec3(kA, 0.0, 0.01), Vec3(1, 0, 0)}};
  std::vector<ContactPoint> c{{Vec3(-kA, 0.0, 0.01), Vec3(-1, 0, 0)},
                              {Vec3(kA, 0.02, 0.01), Vec3(1, 0, 0)},
                              {Vec3(kA, -0.02, 0.01), Vec3(1, 0, 0)},
                              {Vec3(kA, 0.0, -0.02), Vec3(1, 0, 0)},
                              {Vec3(0.01, 0.005, kC), Vec3(0, 0, 1)}};
  c.resize(static_cast<std::size_t>(n));
  return c;
}

struct RandomGrasp {
  std::vector<ContactPoint> contacts;
  FrictionModel model;
};

std::vector<RandomGrasp> random_grasps(int n) {
  Rng rng(20240611 + static_cast<std::uint64_t>(n));
  const std::array<double, 3> half{kA, kB, kC};
  std::vector<RandomGrasp> grasps;
  for (int t = 0; t < 256; ++t) {
    RandomGrasp g;
    for (int i = 0; i < n; ++i) {
      const int face = static_cast<int>(rng.uniform() * 6.0);
      const int axis = face / 2;
      const double sign = face % 2 == 0 ? 1.0 : -1.0;
      Vec3 p, normal = Vec3::Zero();
      for (int k = 0; k < 3; ++k) p[k] = rng.uniform(-half[k], half[k]);
      p[axis] = sign * half[axis];
      normal[axis] = sign;
      if (t % 2 == 1) {
        const Vec3 tilt_axis = normal.cross(rng.unit_vector()).normalized();
        normal = Eigen::AngleAxisd(rng.uniform(0.0, 0.3), tilt_axis) * normal;
      }
      g.contacts.push_back({p, normal});
    }
    g.model.soft_finger = t % 4 == 0;
    grasps.push_back(g);
  }
  return grasps;
}

void BM_Evaluate(benchmark::State& state) {
  const auto contacts = box_grasp(static_cast<int>(state.range(0)));
  for (auto _ : state)
    benchmark::DoNotOptimize(evaluate_force_closure(contacts, Vec3::Zero(), kLambda));
  state.counters["closure"] =
      evaluate_force_closure(contacts, Vec3::Zero(), kLambda).force_closure ? 1 : 0;
}
BENCHMARK(BM_Evaluate)->DenseRange(2, 5)->Unit(benchmark::kMicrosecond);

void BM_Verdict(benchmark::State& state) {
  const auto contacts = box_grasp(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(in_force_closure(contacts, Vec3::Zero(), kLambda));
  state.counters["closure"] = in_force_closure(contacts, Vec3::Zero(), kLambda) ? 1 : 0;
}
BENCHMARK(BM_Verdict)->DenseRange(2, 5)->Unit(benchmark::kMicrosecond);

void BM_EvaluateSoftPair(benchmark::State& state) {
  const auto contacts = box_grasp(2);
  FrictionModel soft;
  soft.soft_finger = true;
  for (auto _ : state)
    benchmark::DoNotOptimize(evaluate_force_closure(contacts, Vec3::Zero(), kLambda, soft));
}
BENCHMARK(BM_EvaluateSoftPair)->Unit(benchmark::kMicrosecond);

void BM_VerdictRandom(benchmark::State& state) {
  const auto grasps = random_grasps(static_cast<int>(state.range(0)));
  std::size_t i = 0;
  int closures = 0;
  for (auto _ : state) {
    const RandomGrasp& g = grasps[i];
    const bool closure = in_force_closure(g.contacts, Vec3::Zero(), kLambda, g.model);
    benchmark::DoNotOptimize(closure);
    closures += closure ? 1 : 0;
    i = (i + 1) % grasps.size();
  }
  state.counters["closure_rate"] =
      benchmark::Counter(closures / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_VerdictRandom)->DenseRange(2, 5)->Unit(benchmark::kMicrosecond);

void BM_EvaluateRandom(benchmark::State& state) {
  const auto grasps = random_grasps(static_cast<int>(state.range(0)));
  std::size_t i = 0;
  for (auto _ : state) {
    const RandomGrasp& g = grasps[i];
    benchmark::DoNotOptimize(evaluate_force_closure(g.contacts, Vec3::Zero(), kLambda, g.model));
    i = (i + 1) % grasps.size();
  }
}
BENCHMARK(BM_EvaluateRandom)->DenseRange(2, 5)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
