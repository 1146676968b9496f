// Forward and inverse kinematics of the bundled iCub model, single thread.
//
// IK per-pose statistics: BM_IkPoseSet solves a fixed set of 1000 poses made by FK from random
// feasible joints (seed 20240601, as in tests/robot/test_ik.cpp), timing each solve in thread
// CPU time; the counters give the median, 95th percentile and maximum time per pose (µs), the
// success rate and the starts used per pose. The plain benchmarks give Google Benchmark's usual
// mean time per call.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <string>
#include <vector>

#include "ugrasp/core/random.hpp"
#include "ugrasp/robot/ik.hpp"
#include "ugrasp/robot/model.hpp"

namespace {

using namespace ugrasp;
using namespace ugrasp::robot;

const RobotModel& model() {
  static const RobotModel m = load_robot_model(std::string(UGRASP_DATA_DIR) + "/robots/icub.yaml");
  return m;
}
const KinematicChain& arm() { return model().chain("right_arm"); }

std::vector<JointVector> random_joints(int n, std::uint64_t seed) {
  const IkSolver solver(arm());
  const Rng rng(seed);
  std::vector<JointVector> qs;
  for (int i = 0; i < n; ++i) {
    Rng r = rng.stream(static_cast<std::uint64_t>(i));
    qs.push_back(solver.random_feasible(r));
  }
  return qs;
}

// Joint vectors with each joint, with probability 1/2, within 5 % of the range from one of its
// bounds (uniform otherwise), kept when feasible: poses near the edge of the workspace and near
// singular stretched-arm postures, harder than uniform ones.
std::vector<JointVector> near_limit_joints(int n, std::uint64_t seed) {
  const KinematicChain& c = arm();
  Rng rng(seed);
  std::vector<JointVector> qs;
  while (static_cast<int>(qs.size()) < n) {
    JointVector q(c.num_joints());
    for (int j = 0; j < c.num_joints(); ++j) {
      const double span = c.upper()[j] - c.lower()[j];
      if (rng.uniform() < 0.5) {
        q[j] = rng.uniform(c.lower()[j], c.upper()[j]);
      } else {
        const double u = rng.uniform(0.0, 0.05 * span);
        q[j] = rng.uniform() < 0.5 ? c.lower()[j] + u : c.upper()[j] - u;
      }
    }
    if (c.is_feasible(q, 0.0)) qs.push_back(q);
  }
  return qs;
}

// Thread CPU time (µs): per-solve times stay meaningful on a loaded shared machine.
double thread_cpu_us() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

std::vector<Pose> poses_of(const std::vector<JointVector>& qs) {
  std::vector<Pose> poses;
  for (const auto& q : qs) poses.push_back(arm().tip_pose(q));
  return poses;
}

void BM_FkTip(benchmark::State& state) {
  const auto qs = random_joints(1024, 1);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(arm().tip(qs[i++ & 1023]));
  }
}
BENCHMARK(BM_FkTip);

void BM_FkAllFrames(benchmark::State& state) {
  const auto qs = random_joints(1024, 1);
  FrameList frames;
  std::size_t i = 0;
  for (auto _ : state) {
    arm().frames(qs[i++ & 1023], frames);
    benchmark::DoNotOptimize(frames.data());
  }
}
BENCHMARK(BM_FkAllFrames);

void BM_TipAndJacobian(benchmark::State& state) {
  const auto qs = random_joints(1024, 1);
  Jacobian jac;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(arm().tip_and_jacobian(qs[i++ & 1023], jac));
    benchmark::DoNotOptimize(jac.data());
  }
}
BENCHMARK(BM_TipAndJacobian);

void BM_FingerFrames(benchmark::State& state) {
  const Hand& hand = model().hand("right_hand");
  const JointVector open = hand.posture("open"), closed = hand.posture("closed");
  FrameList frames;
  double s = 0;
  for (auto _ : state) {
    const JointVector m = Hand::interpolate(open, closed, s);
    for (int f = 0; f < hand.num_fingers(); ++f) {
      hand.finger_frames(f, m, frames);
      benchmark::DoNotOptimize(frames.data());
    }
    s = s > 1 ? 0 : s + 0.01;
  }
}
BENCHMARK(BM_FingerFrames);

// Per-pose timing over a fixed pose set: median / p95 / max (µs) and success rate.
void run_pose_set(benchmark::State& state, const std::vector<Pose>& poses, int solutions) {
  IkOptions o;
  o.solutions = solutions;
  o.max_attempts = std::max(o.max_attempts, 8 * solutions);
  const IkSolver solver(arm(), o);
  std::vector<double> us;
  int solved = 0, attempts = 0;
  for (auto _ : state) {
    us.clear();
    solved = attempts = 0;
    for (const Pose& p : poses) {
      const double t0 = thread_cpu_us();
      const IkResult r = solver.solve(p);
      const double t1 = thread_cpu_us();
      benchmark::DoNotOptimize(r.solutions.data());
      us.push_back(t1 - t0);
      solved += static_cast<int>(r.solutions.size()) >= solutions;
      attempts += r.attempts;
    }
  }
  std::sort(us.begin(), us.end());
  const auto pct = [&](double p) { return us[static_cast<std::size_t>(p * (us.size() - 1))]; };
  state.counters["median_us"] = pct(0.5);
  state.counters["p95_us"] = pct(0.95);
  state.counters["max_us"] = us.back();
  state.counters["success_pct"] = 100.0 * solved / static_cast<double>(poses.size());
  state.counters["starts_per_pose"] = attempts / static_cast<double>(poses.size());
}

void BM_IkPoseSet(benchmark::State& state) {
  static const auto poses = poses_of(random_joints(1000, 20240601));
  run_pose_set(state, poses, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_IkPoseSet)->Arg(1)->Arg(4)->Iterations(3)->Unit(benchmark::kMillisecond);

void BM_IkNearLimitPoseSet(benchmark::State& state) {
  static const auto poses = poses_of(near_limit_joints(1000, 31337));
  run_pose_set(state, poses, 1);
}
BENCHMARK(BM_IkNearLimitPoseSet)->Iterations(3)->Unit(benchmark::kMillisecond);

// The "poses 1 m away": 1000 targets 1 m from reachable palm poses (random direction,
// same orientation), all unreachable; most are beyond the reach bound, the others use every start.
void BM_IkOneMetreAway(benchmark::State& state) {
  static const auto poses = [] {
    const auto qs = random_joints(1000, 4711);
    Rng rng(4712);
    std::vector<Pose> v;
    for (const auto& q : qs) {
      const Pose palm = arm().tip_pose(q);
      v.emplace_back(palm.rotation, palm.translation + 1.0 * rng.unit_vector());
    }
    return v;
  }();
  run_pose_set(state, poses, 1);
}
BENCHMARK(BM_IkOneMetreAway)->Iterations(3)->Unit(benchmark::kMillisecond);

void BM_IkOnePose(benchmark::State& state) {
  const auto poses = poses_of(random_joints(256, 5));
  const IkSolver solver(arm());
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(solver.solve(poses[i++ & 255]).solutions.data());
}
BENCHMARK(BM_IkOnePose)->Unit(benchmark::kMicrosecond);

void BM_IkBeyondReach(benchmark::State& state) {
  const IkSolver solver(arm());
  const Pose far(Quat::Identity(), Vec3(-1.0, 0.11, 0.17));
  for (auto _ : state) benchmark::DoNotOptimize(solver.solve(far).status);
}
BENCHMARK(BM_IkBeyondReach);

void BM_IkUnreachableInsideReach(benchmark::State& state) {
  const IkSolver solver(arm());
  const Pose behind(Quat::Identity(), Vec3(0.25, 0.0, -0.25));  // behind the back, low
  for (auto _ : state) benchmark::DoNotOptimize(solver.solve(behind).status);
}
BENCHMARK(BM_IkUnreachableInsideReach)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
