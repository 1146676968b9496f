// The grasp stage (paper §4.1) on the iCub right hand (data/robots/icub.yaml) and the paper's
// four objects (data/objects/), each standing on the table in front of the robot: frame along
// the root axes, 0.30 m in front of and 0.10 m to the right of the waist (root frame x
// backward, y right, z up), bottom on the table top at z = -0.15 (table box centre
// (-0.45, 0, -0.165), 0.6 × 1.2 × 0.03 m).
//
// BM_Succeeds_<object>: the simulated closing with the binary verdict of Eq. (8)
// (GraspSimulator::succeeds), single thread, over every hand pose sample_hand_poses gives at
// that pose (default options; one iteration = each pose once, so the mean covers the whole mix
// of outcomes), no environment (the planner drops the poses whose open hand touches the table
// before it simulates). Counters: per_call (CPU time per simulation), the poses and the fraction of
// each outcome (simulate() once per pose, outside the timing). BM_Simulate_<object>: the same with
// every detail (contacts, ε with Qhull).
//
// BM_PlanGrasps_Box/threads:<n>: plan_grasps on the box with the table (default 144 poses,
// K = 200 representatives, the default IK options, start joints of data/scenes/box_front.yaml)
// and the particle set of one estimate_pose run (20 synthetic points, σ = 5 mm, seen from the
// iCub left eye), made once before timing; the CPU column is the whole process's (all threads).
// Counters: sampled, unreachable, colliding and scored hand poses, and the simulations run (scored
// × (K + 1): K binary ones each and one full one at the most likely pose). BM_ScoreAllPoses_Box:
// Eq. (7) for all 144 poses × 200 representatives (target: <= 1 s on 2 cores; per_sim is wall time
// per simulation). BM_Representatives: select_representatives (K = 200) on that particle set.
//
// Run with --benchmark_repetitions=5 --benchmark_report_aggregates_only=true for medians.
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "ugrasp/core/parallel.hpp"
#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/estimate/representatives.hpp"
#include "ugrasp/grasp/grasp_planner.hpp"
#include "ugrasp/grasp/grasp_simulation.hpp"
#include "ugrasp/grasp/hand_poses.hpp"
#include "ugrasp/io/object_file.hpp"
#include "ugrasp/robot/model.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace {

using namespace ugrasp;
using namespace ugrasp::grasp;

constexpr double kTableTop = -0.15;
const EnvironmentBox kTable{"table", Pose(Quat::Identity(), Vec3(-0.45, 0.0, -0.165)),
                            Vec3(0.6, 1.2, 0.03)};
const Vec3 kLeftEye(-0.0564, -0.034, 0.34685);  // iCub v2 left eye, root frame
// data/scenes/box_front.yaml's start joints (rad): torso 3, shoulder 3, elbow, wrist 3.
const std::vector<double> kStartJoints{0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0};

const robot::RobotModel& icub() {
  static const robot::RobotModel model =
      robot::load_robot_model(std::string(UGRASP_DATA_DIR) + "/robots/icub.yaml");
  return model;
}
const robot::Hand& right_hand() { return icub().hand("right_hand"); }

const AnyShape& shape_of(const std::string& name) {
  static std::map<std::string, AnyShape> cache;  // node-based: references stay valid
  auto it = cache.find(name);
  if (it == cache.end())
    it = cache
             .emplace(name, io::load_object_file(std::string(UGRASP_DATA_DIR) + "/objects/" + name +
                                                 ".yaml")
                                .shape)
             .first;
  return it->second;
}

// The object resting on the table top, its frame along the root axes, 0.30 m in front of and
// 0.10 m to the right of the waist.
Pose resting_pose(const AnyShape& shape) {
  const double bottom = std::visit([](const auto& s) { return s.bounding_box().min().z(); }, shape);
  return Pose(Quat::Identity(), Vec3(-0.30, 0.10, kTableTop - bottom));
}

// One object's simulator, pose and sampled hand poses, with the outcome of each pose.
struct SimulationCase {
  GraspSimulator sim;
  Pose object;
  std::vector<HandPoseCandidate> poses;
  std::array<int, 5> outcomes{};  // indexed by GraspTest (kNone = success)
};

const SimulationCase& simulation_case(const std::string& name) {
  static std::map<std::string, SimulationCase> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    const AnyShape& shape = shape_of(name);
    const Pose object = resting_pose(shape);
    SimulationCase c{GraspSimulator(right_hand(), shape),
                     object,
                     sample_hand_poses(shape, object, *right_hand().grasp()),
                     {}};
    for (const auto& p : c.poses)
      ++c.outcomes[static_cast<int>(c.sim.simulate(p.palm, object).failed)];
    it = cache.emplace(name, std::move(c)).first;
  }
  return it->second;
}

void outcome_counters(benchmark::State& state, const SimulationCase& c) {
  const double n = static_cast<double>(c.poses.size());
  state.counters["poses"] = n;
  state.counters["success"] = c.outcomes[static_cast<int>(GraspTest::kNone)] / n;
  state.counters["penetration"] = c.outcomes[static_cast<int>(GraspTest::kPenetration)] / n;
  state.counters["no_contact"] = c.outcomes[static_cast<int>(GraspTest::kNoContact)] / n;
  state.counters["timing"] = c.outcomes[static_cast<int>(GraspTest::kContactTiming)] / n;
  state.counters["no_closure"] = c.outcomes[static_cast<int>(GraspTest::kForceClosure)] / n;
}

// One iteration simulates every sampled pose once, so the mean covers the whole mix whatever
// the iteration count; per_call is the CPU time per simulation (a rate counter divides by CPU
// time unless the benchmark uses real time).
void per_call_counters(benchmark::State& state, const SimulationCase& c) {
  outcome_counters(state, c);
  state.counters["per_call"] = benchmark::Counter(
      static_cast<double>(c.poses.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_Succeeds(benchmark::State& state, const std::string& name) {
  const SimulationCase& c = simulation_case(name);
  for (auto _ : state)
    for (const auto& p : c.poses) benchmark::DoNotOptimize(c.sim.succeeds(p.palm, c.object));
  per_call_counters(state, c);
}

void BM_Simulate(benchmark::State& state, const std::string& name) {
  const SimulationCase& c = simulation_case(name);
  for (auto _ : state)
    for (const auto& p : c.poses) {
      const GraspOutcome o = c.sim.simulate(p.palm, c.object);
      benchmark::DoNotOptimize(o.force_closure.epsilon);
    }
  per_call_counters(state, c);
}

// Registered under the names BM_Succeeds_<object>, BM_Simulate_<object>.
[[maybe_unused]] const bool kSimulationRegistered = [] {
  for (const char* name : {"box", "glue_stick", "ball", "horse"}) {
    benchmark::RegisterBenchmark(("BM_Succeeds_" + std::string(name)).c_str(), BM_Succeeds,
                                 std::string(name))
        ->Unit(benchmark::kMillisecond)
        ->MinTime(0.2);
    benchmark::RegisterBenchmark(("BM_Simulate_" + std::string(name)).c_str(), BM_Simulate,
                                 std::string(name))
        ->Unit(benchmark::kMillisecond)
        ->MinTime(0.2);
  }
  return true;
}();

// The box's pose distribution: one estimate from a synthetic cloud of the resting box.
const estimate::PoseEstimate& box_estimate() {
  static const estimate::PoseEstimate est = [] {
    const Box& box = std::get<Box>(shape_of("box"));
    synth::SynthOptions so;
    so.points = 20;
    so.sigma = 0.005;
    so.seed = 2014;
    const auto cloud = synth::make_synthetic_cloud(box, resting_pose(box), kLeftEye, so);
    estimate::EstimateOptions eo;
    eo.series.seed = 1;
    return estimate::estimate_pose(box, cloud.points, kLeftEye, eo);
  }();
  return est;
}

GraspProblem box_problem() {
  return GraspProblem{.robot = &icub(),
                      .arm_chain = "right_arm",
                      .hand = "right_hand",
                      .object = shape_of("box"),
                      .particles = box_estimate().series.particles,
                      .most_likely = box_estimate().series.best.pose,
                      .environment = {kTable},
                      .start_joints = kStartJoints};
}

void BM_PlanGrasps_Box(benchmark::State& state) {
  const GraspProblem pb = box_problem();
  GraspPlannerOptions o;
  o.threads = static_cast<unsigned>(state.range(0));
  GraspPlan plan;
  for (auto _ : state) {
    plan = plan_grasps(pb, o);
    benchmark::DoNotOptimize(plan.grasps.data());
  }
  const auto k = static_cast<double>(plan.representatives.poses.size());
  state.counters["particles"] = static_cast<double>(pb.particles.size());
  state.counters["sampled"] = plan.counts.sampled;
  state.counters["unreachable"] = plan.counts.unreachable;
  state.counters["colliding"] = plan.counts.colliding;
  state.counters["scored"] = plan.counts.scored;
  state.counters["representatives"] = k;
  state.counters["simulations"] = plan.counts.scored * (k + 1.0);
  state.counters["best_score"] = plan.grasps.empty() ? 0.0 : plan.grasps.front().score;
}
BENCHMARK(BM_PlanGrasps_Box)
    ->ArgName("threads")
    ->Arg(2)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// Step 4 of plan_grasps (Eq. 7) for every sampled box pose, as if all were reachable and
// collision-free: 144 poses × K = 200 representatives of the estimate, one binary simulation
// each (no table: every one runs a full closing), parallel_for as in the planner.
void BM_ScoreAllPoses_Box(benchmark::State& state) {
  const AnyShape& box = shape_of("box");
  const auto& est = box_estimate();
  const GraspSimulator sim(right_hand(), box);
  const auto poses = sample_hand_poses(box, est.series.best.pose, *right_hand().grasp());
  const estimate::RepresentativeSet reps = estimate::select_representatives(est.series.particles);
  const std::size_t k = reps.poses.size();
  const auto threads = static_cast<unsigned>(state.range(0));
  std::vector<std::uint8_t> success(poses.size() * k, 0);
  for (auto _ : state) {
    parallel_for(success.size(), threads, [&](std::size_t n) {
      success[n] = sim.succeeds(poses[n / k].palm, reps.poses[n % k]) ? 1 : 0;
    });
    benchmark::DoNotOptimize(success.data());
  }
  double successes = 0.0;
  for (const std::uint8_t v : success) successes += v;
  state.counters["poses"] = static_cast<double>(poses.size());
  state.counters["representatives"] = static_cast<double>(k);
  state.counters["simulations"] = static_cast<double>(success.size());
  state.counters["success"] = successes / static_cast<double>(success.size());
  state.counters["per_sim"] = benchmark::Counter(
      static_cast<double>(success.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ScoreAllPoses_Box)
    ->ArgName("threads")
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_Representatives(benchmark::State& state) {
  const auto& particles = box_estimate().series.particles;
  estimate::RepresentativeOptions o;
  o.count = 200;
  estimate::RepresentativeSet reps;
  for (auto _ : state) {
    reps = estimate::select_representatives(particles, o);
    benchmark::DoNotOptimize(reps.poses.data());
  }
  state.counters["particles"] = static_cast<double>(particles.size());
  state.counters["representatives"] = static_cast<double>(reps.poses.size());
  state.counters["input_ess"] = reps.input_ess;
}
BENCHMARK(BM_Representatives)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
