// The reach planner (paper §4.2, Eq. 10; include/ugrasp/plan/reach_planner.hpp) on the iCub
// reaching scene data/scenes/box_front.yaml: the box standing on the table in front of the
// robot, its particle set from a 20-point synthetic cloud (σ = 5 mm, synth seed 3, seen from the
// iCub left eye) and its grasps ranked by `ugrasp grasp`, all made once with the built CLI before
// timing, as the plan tests and .ci/demo make them.
//
// BM_PlanReach/<planner>: one iteration plans with seeds 1..20 (default options otherwise:
// K = 30 representatives, 5 s over at most 4 grasps, 200 shortcuts; threads = 2) and reports,
// over the 20 runs, the median and 95th percentile (nearest rank, the 19th of 20) of the wall time
// of plan_reach (total_*: representatives, goals' IK, search, post-processing) and of the tree
// search alone (search_*), and the cost-function evaluations per second of the time spent in them
// (cost_evals_per_s; the cache's distinct states).
//
// Run: ugrasp_bench_plan --benchmark_min_time=1x (one iteration = 20 plans).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "ugrasp/estimate/particles_file.hpp"
#include "ugrasp/io/object_file.hpp"
#include "ugrasp/plan/reach_planner.hpp"
#include "ugrasp/robot/model.hpp"

namespace {

using namespace ugrasp;

const std::string kData = UGRASP_DATA_DIR;

struct Inputs {
  robot::RobotModel robot;
  plan::ReachProblem problem;
};

std::string run(const std::string& args) {
  const std::string cmd = std::string("'") + UGRASP_CLI + "' " + args + " >/dev/null";
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("failed: " + cmd);
  return cmd;
}

const Inputs& inputs() {
  static const Inputs in = [] {
    const std::string dir = (std::filesystem::temp_directory_path() / "ugrasp_bench_plan").string();
    std::filesystem::create_directories(dir);
    const std::string box = kData + "/objects/box.yaml", scene = kData + "/scenes/box_front.yaml";
    const std::string vp = " --viewpoint -0.0564,-0.034,0.34685";
    run("synth --shape " + box + " --pose -0.30,0.10,-0.1075,1,0,0,0" + vp +
        " --points 20 --sigma 0.005 --seed 3 -o " + dir + "/cloud.ply");
    run("estimate --shape " + box + " --cloud " + dir + "/cloud.ply" + vp + " --seed 1 -o " + dir +
        "/particles.json");
    run("grasp --shape " + box + " --particles " + dir + "/particles.json --scene " + scene +
        " -o " + dir + "/grasps.json");
    std::ifstream g(dir + "/grasps.json");
    const auto j = nlohmann::json::parse(g);
    std::vector<plan::GraspTarget> grasps;
    for (const auto& x : j["grasps"]) {
      plan::GraspTarget t;
      const auto& p = x["hand_pose"]["position"];
      const auto& q = x["hand_pose"]["orientation"];
      t.palm =
          Pose(Quat(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(), q[3].get<double>()),
               Vec3(p[0].get<double>(), p[1].get<double>(), p[2].get<double>()));
      t.approach = Vec3(x["approach"][0].get<double>(), x["approach"][1].get<double>(),
                        x["approach"][2].get<double>());
      t.arm_joints.resize(Eigen::Index(x["arm_joints"].size()));
      for (std::size_t k = 0; k < x["arm_joints"].size(); ++k)
        t.arm_joints[Eigen::Index(k)] = x["arm_joints"][k].get<double>();
      grasps.push_back(t);
    }
    return Inputs{robot::load_robot_model(kData + "/robots/icub.yaml"),
                  plan::ReachProblem{
                      .robot = nullptr,
                      .arm_chain = "right_arm",
                      .hand = "right_hand",
                      .object = io::load_object_file(box).shape,
                      .particles = estimate::read_particles_file(dir + "/particles.json").particles,
                      .environment = {{"table", Pose(Quat::Identity(), Vec3(-0.45, 0.0, -0.165)),
                                       Vec3(0.6, 1.2, 0.03)}},
                      .start_joints = {0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0},
                      .grasps = grasps}};
  }();
  return in;
}

double quantile_rank(std::vector<double> v, double q) {  // nearest rank
  std::sort(v.begin(), v.end());
  const std::size_t k = std::size_t(std::ceil(q * double(v.size())));
  return v[std::min(v.size(), std::max<std::size_t>(k, 1)) - 1];
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return 0.5 * (v[(v.size() - 1) / 2] + v[v.size() / 2]);
}

void BM_PlanReach(benchmark::State& state, plan::PlannerKind kind) {
  const Inputs& in = inputs();
  plan::ReachProblem pb = in.problem;
  pb.robot = &in.robot;
  std::vector<double> total, search;
  double calls = 0.0, cost_seconds = 0.0;
  int failed = 0;
  for (auto _ : state) {
    for (std::uint32_t seed = 1; seed <= 20; ++seed) {
      plan::ReachPlannerOptions o;
      o.planner = kind;
      o.seed = seed;
      o.threads = 2;
      try {
        const plan::ReachPath r = plan::plan_reach(pb, o);
        total.push_back(r.total_seconds);
        search.push_back(r.planning_seconds);
        calls += double(r.cost_calls);
        cost_seconds += r.cost_seconds;
      } catch (const NoSolution&) {
        ++failed;
      }
    }
  }
  if (total.empty()) {
    state.SkipWithError("no path for any seed");
    return;
  }
  state.counters["total_median_s"] = median(total);
  state.counters["total_p95_s"] = quantile_rank(total, 0.95);
  state.counters["search_median_s"] = median(search);
  state.counters["search_p95_s"] = quantile_rank(search, 0.95);
  state.counters["cost_evals_per_s"] = calls / cost_seconds;
  state.counters["failed"] = failed;
}

BENCHMARK_CAPTURE(BM_PlanReach, bitrrt, plan::PlannerKind::kBiTrrt)
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_PlanReach, rrtconnect, plan::PlannerKind::kRrtConnect)
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
