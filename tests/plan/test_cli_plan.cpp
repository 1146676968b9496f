// `ugrasp plan` through the built binary on the bundled scene, with a grasps.json made here by
// synth -> estimate -> grasp: the path's ends, every waypoint and every segment re-checked at 10x
// the planner's resolution, the same path for a seed at any thread count, OMPL's BiTRRT stuck at
// the high-cost goal, bad input (exit 2, no output file), a goal inside the table and no path in
// the time limit (exit 3, the grasps tried written). The BiTRRT-vs-RRTConnect comparison over 20
// seeds is in test_reach_planner.cpp (in process, cheaper).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/cli_run.hpp"
#include "grasp/grasp_test_util.hpp"
#include "plan/plan_test_util.hpp"
#include "ugrasp/estimate/particles_file.hpp"
#include "ugrasp/estimate/representatives.hpp"
#include "ugrasp/plan/reach_cost.hpp"
#include "ugrasp/robot/ik.hpp"

namespace ugrasp::plan {
namespace {

using ::testing::HasSubstr;
using ugrasp::test::CliRun;
namespace fs = std::filesystem;

const std::string kData = UGRASP_DATA_DIR;
const std::string kBox = kData + "/objects/box.yaml";
const std::string kScene = kData + "/scenes/box_front.yaml";
using test::kStart;

std::string path(const std::string& name) {
  return ugrasp::test::test_dir("ugrasp_cli_plan") + "/" + name;
}
std::string read(const std::string& file) { return ugrasp::test::read_text(file); }
void write(const std::string& file, const std::string& text) {
  ugrasp::test::write_text(file, text);
}

// particles.json and grasps.json of the box at the scene's truth, made once.
struct Inputs {
  std::string particles, grasps;
};
const Inputs& inputs() {
  static const Inputs in = [] {
    Inputs r{path("particles.json"), path("grasps.json")};
    const std::string cloud = path("cloud.ply"), vp = " --viewpoint -0.0564,-0.034,0.34685";
    CliRun c =
        ugrasp::test::run_cli("synth --shape " + kBox + " --pose -0.30,0.10,-0.1075,1,0,0,0" + vp +
                              " --points 20 --sigma 0.005 --seed 3 -o " + cloud);
    EXPECT_EQ(c.code, 0) << c.err;
    c = ugrasp::test::run_cli("estimate --shape " + kBox + " --cloud " + cloud + vp +
                              " --seed 1 -o " + r.particles);
    EXPECT_EQ(c.code, 0) << c.err;
    c = ugrasp::test::run_cli("grasp --shape " + kBox + " --particles " + r.particles +
                              " --scene " + kScene + " -o " + r.grasps);
    EXPECT_EQ(c.code, 0) << c.err;
    return r;
  }();
  return in;
}

CliRun plan_cli(const std::string& extra, const std::string& scene = kScene,
                const std::string& grasps = inputs().grasps) {
  return ugrasp::test::run_cli("plan --scene " + scene + " --particles " + inputs().particles +
                               " --grasps " + grasps + " " + extra);
}

robot::JointVector joints(const nlohmann::json& a) {
  robot::JointVector q(Eigen::Index(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i) q[Eigen::Index(i)] = a[i].get<double>();
  return q;
}

// The cost and validity model the planner used (same representatives and environment).
struct Model {
  const robot::KinematicChain& chain = grasp::test::icub().chain("right_arm");
  const robot::Hand& hand = grasp::test::icub().hand("right_hand");
  std::unique_ptr<ReachCost> cost;
  Model() {
    const auto pf = estimate::read_particles_file(inputs().particles);
    estimate::RepresentativeOptions ro;
    ro.count = 30;
    const auto reps = estimate::select_representatives(pf.particles, ro);
    const std::vector<grasp::EnvironmentBox> env{
        {"table", Pose(Quat::Identity(), Vec3(-0.45, 0.0, -0.165)), Vec3(0.6, 1.2, 0.03)}};
    cost = std::make_unique<ReachCost>(chain, &hand, hand.posture(hand.grasp()->open),
                                       grasp::test::paper_box(), reps.poses, reps.weights, env);
  }
};
const Model& model() {
  static const Model m;
  return m;
}

TEST(CliPlan, PathStartsAtTheStartEndsAtTheGraspAndIsValidAtTenTimesTheResolution) {
  const std::string out = path("path.json");
  const CliRun r = plan_cli("--seed 1 -o " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(read(out));
  EXPECT_EQ(j["format"], "ugrasp.path/1");
  EXPECT_EQ(j["parameters"]["planner"], "bitrrt");
  const auto grasps = nlohmann::json::parse(read(inputs().grasps));
  const int gi = j["grasp_index"];
  const auto& w = j["waypoints"];
  ASSERT_GE(w.size(), 3u);
  EXPECT_EQ(joints(w.front()["joints"]), joints(nlohmann::json(kStart)));  // exactly
  EXPECT_EQ(joints(w.back()["joints"]), joints(grasps["grasps"][std::size_t(gi)]["arm_joints"]));
  const int pre = j["pregrasp_waypoint"];
  ASSERT_GT(pre, 0);
  ASSERT_LT(pre, int(w.size()) - 1);
  // The pre-grasp puts the palm 5 cm back along the approach.
  const auto& g = grasps["grasps"][std::size_t(gi)];
  const Vec3 hp(g["hand_pose"]["position"][0], g["hand_pose"]["position"][1],
                g["hand_pose"]["position"][2]);
  const Vec3 ap(g["approach"][0], g["approach"][1], g["approach"][2]);
  const Vec3 palm = model().chain.tip(joints(w[std::size_t(pre)]["joints"])).translation();
  EXPECT_LT((palm - (hp - 0.05 * ap)).norm(), 1e-4);

  // Every waypoint and every segment at 10x the planner's validity step: inside the limits and
  // constraints, clear of the table and of self-collision, and (before the approach) of the
  // object at its most likely pose.
  const double step = j["parameters"]["validity_step"].get<double>() / 10.0;
  ASSERT_GT(step, 0.0);
  const Pose most_likely = model().cost->hypotheses().front();
  int checked = 0;
  double max_cost = 0.0;
  for (std::size_t k = 0; k + 1 < w.size(); ++k) {
    const robot::JointVector a = joints(w[k]["joints"]), b = joints(w[k + 1]["joints"]);
    const int n = std::max(1, int(std::ceil((b - a).norm() / step)));
    const bool approach = w[k + 1]["approach"].get<bool>();
    for (int s = 0; s <= n; ++s) {
      const robot::JointVector q = a + (b - a) * (double(s) / n);
      ASSERT_TRUE(model().chain.is_feasible(q, 1e-9)) << k;
      ASSERT_GT(model().cost->collision_clearance(q), 0.0) << k << " " << s;
      if (!approach) {
        ASSERT_GT(model().cost->object_distance(q, most_likely), 0.0) << k << " " << s;
      }
      ++checked;
    }
    if (!approach) max_cost = std::max(max_cost, w[k]["cost"].get<double>());
    // The reported cost is the model's.
    EXPECT_NEAR(w[k]["cost"].get<double>(), model().cost->cost(a), 1e-9 * model().cost->cost(a));
  }
  EXPECT_GT(checked, 100);
  EXPECT_NEAR(j["path"]["max_cost"].get<double>(),
              std::max(max_cost, w[std::size_t(pre)]["cost"].get<double>()), 1e-9);
  EXPECT_GT(j["timing"]["cost_calls"].get<double>(), 0.0);
}

// Same inputs and seed, the same path.json with 1, 2 and 8 threads, byte for byte once the
// timing is left out (--threads spreads only the goals' IK and the waypoints' distances);
// another seed gives another path, so the comparison can fail.
TEST(CliPlan, SameSeedSamePathForAnyThreadCount) {
  std::vector<nlohmann::ordered_json> runs;
  std::vector<std::string> texts;
  for (const std::string threads : {"1", "2", "8"}) {
    const CliRun r = plan_cli("--seed 7 --threads " + threads);
    ASSERT_EQ(r.code, 0) << r.err;
    auto j = nlohmann::ordered_json::parse(r.out);
    j.erase("timing");
    for (auto& t : j["grasps_tried"]) t.erase("planning_seconds");
    texts.push_back(j.dump(1));
    runs.push_back(std::move(j));
  }
  EXPECT_EQ(texts[0], texts[1]);  // everything but the clock
  EXPECT_EQ(texts[0], texts[2]);
  const CliRun other = plan_cli("--seed 8 --threads 2");
  ASSERT_EQ(other.code, 0) << other.err;
  EXPECT_NE(runs[0]["waypoints"], nlohmann::ordered_json::parse(other.out)["waypoints"]);
  // Which grasp was reached, and the grasps tried before it.
  const auto& ja = runs[0];
  ASSERT_TRUE(ja["grasps_tried"].is_array());
  ASSERT_FALSE(ja["grasps_tried"].empty());
  EXPECT_EQ(ja["grasps_tried"].back()["index"], ja["grasp_index"]);
  EXPECT_EQ(ja["grasps_tried"].back()["outcome"], "reached");
  EXPECT_NEAR(ja["grasps_tried"].front()["time_share"].get<double>(), 5.0 / 4, 1e-12);
  EXPECT_EQ(ja["skipped_grasps"].size() + 1, ja["grasps_tried"].size());
}

// OMPL 1.5.2's BiTRRT tests its goal tree's edges along the final path, so that tree cannot
// leave the pre-grasp (196 m^-1 on seeds 1 and 2, ten times the start's; 222 m^-1 before the
// palm box was placed where icub-models has it) downhill; with the paper's
// nFail_max = 150 it finds no path where the growth-direction test finds one in tens of ms.
TEST(CliPlan, OmplBiTrrtTestedAlongThePathIsStuckAtTheHighCostGoal) {
  for (const char* seed : {"1", "2"}) {
    const CliRun ours = plan_cli(std::string("--time-limit 1 --seed ") + seed);
    ASSERT_EQ(ours.code, 0) << ours.err;
    const auto j = nlohmann::json::parse(ours.out);
    EXPECT_LT(j["timing"]["planning_seconds"].get<double>(), 0.5);
    EXPECT_GT(j["waypoints"][j["pregrasp_waypoint"].get<std::size_t>()]["cost"].get<double>(),
              150.0);
    const CliRun ompl =
        plan_cli(std::string("--planner ompl-bitrrt --time-limit 1 --seed ") + seed);
    EXPECT_EQ(ompl.code, 3) << ompl.err;
  }
}

// A scene file like the bundled one with some fields replaced.
std::string scene_with(const std::string& start, const std::string& obstacles) {
  const std::string file =
      path("scene_" + std::to_string(std::hash<std::string>()(start + obstacles)) + ".yaml");
  write(file, "format: ugrasp.scene/1\nrobot: " + kData + "/robots/icub.yaml\narm: right\n" +
                  "start_joints: " + start + "\n" +
                  "table: {position: [-0.45, 0.0, -0.165], orientation: [1, 0, 0, 0], size: "
                  "[0.6, 1.2, 0.03]}\nobstacles: " +
                  obstacles + "\nobject: " + kBox + "\n");
  return file;
}

void expect_rejected(const CliRun& r, int code, const std::string& field, const std::string& out) {
  EXPECT_EQ(r.code, code) << r.err;
  EXPECT_THAT(r.err, HasSubstr(field));
  EXPECT_FALSE(fs::exists(out)) << out;
}

TEST(CliPlan, BadInputExitsTwoWithoutOutput) {
  const std::string out = path("bad_path.json");
  fs::remove(out);
  // grasps.json of another format: particles.json.
  expect_rejected(plan_cli("-o " + out, kScene, inputs().particles), 2, "format", out);
  // Empty grasps.
  auto g = nlohmann::json::parse(read(inputs().grasps));
  g["grasps"] = nlohmann::json::array();
  write(path("empty_grasps.json"), g.dump());
  expect_rejected(plan_cli("-o " + out, kScene, path("empty_grasps.json")), 2, "grasps: empty",
                  out);
  // Arm joints of the wrong length.
  g = nlohmann::json::parse(read(inputs().grasps));
  g["grasps"][0]["arm_joints"].erase(0);
  write(path("short_grasps.json"), g.dump());
  expect_rejected(plan_cli("-o " + out, kScene, path("short_grasps.json")), 2,
                  "grasps[0].arm_joints", out);
  // Start joints: wrong count, outside the limits, in collision (an obstacle on the hand).
  expect_rejected(plan_cli("-o " + out, scene_with("[0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0]", "[]")),
                  2, "start_joints", out);
  expect_rejected(
      plan_cli("-o " + out, scene_with("[0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 3.0]", "[]")), 2,
      "start_joints: outside the joint limits", out);
  robot::JointVector q(10);
  for (int i = 0; i < 10; ++i) q[i] = kStart[std::size_t(i)];
  const Vec3 p = model().chain.tip(q).translation();
  const std::string box = "[{name: block, position: [" + std::to_string(p.x()) + ", " +
                          std::to_string(p.y()) + ", " + std::to_string(p.z()) +
                          "], size: [0.05, 0.05, 0.05]}]";
  expect_rejected(
      plan_cli("-o " + out, scene_with("[0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0]", box)), 2,
      "start_joints: in collision", out);
  // The same scene without the block plans: the rejection was the block's doing.
  EXPECT_EQ(plan_cli("", scene_with("[0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0]", "[]")).code, 0);
  // Options.
  expect_rejected(plan_cli("--planner prm -o " + out), 2, "--planner", out);
  expect_rejected(plan_cli("--time-limit 0 -o " + out), 2, "time_limit", out);
}

// A grasp whose hand is inside the table (the best grasp moved 6 cm down, its arm joints by IK)
// is reported with the reason and never planned through: exit 3, no output.
TEST(CliPlan, GoalInsideTheTableIsReportedNotPlannedThrough) {
  const std::string out = path("table_path.json");
  fs::remove(out);
  auto g = nlohmann::json::parse(read(inputs().grasps));
  auto& best = g["grasps"][0];
  const Vec3 p(best["hand_pose"]["position"][0].get<double>(),
               best["hand_pose"]["position"][1].get<double>(),
               best["hand_pose"]["position"][2].get<double>() - 0.06);
  const auto& o = best["hand_pose"]["orientation"];
  const Pose target(
      Quat(o[0].get<double>(), o[1].get<double>(), o[2].get<double>(), o[3].get<double>()), p);
  robot::IkOptions ik;
  ik.initial = joints(best["arm_joints"]);
  const robot::IkResult sol = robot::solve_ik(model().chain, target, ik);
  ASSERT_TRUE(sol.solved());
  // The palm is inside the table (top at z = -0.15, bottom at -0.18).
  ASSERT_LT(model().cost->collision_clearance(sol.solutions[0].joints), 0.0);
  best["hand_pose"]["position"] = {p.x(), p.y(), p.z()};
  best["arm_joints"] =
      std::vector<double>(sol.solutions[0].joints.data(), sol.solutions[0].joints.data() + 10);
  g["grasps"] = nlohmann::json::array({best});
  write(path("table_grasps.json"), g.dump());
  const CliRun r = plan_cli("-o " + out, kScene, path("table_grasps.json"));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_THAT(r.err, HasSubstr("grasps[0]"));
  EXPECT_THAT(r.err, HasSubstr("in collision"));
  EXPECT_FALSE(fs::exists(out));
}

// A scene whose arm the robot file lacks: exit 2 naming the scene's arm field, no output.
TEST(CliPlan, SceneArmTheRobotLacksExitsTwo) {
  const std::string out = path("arm_path.json");
  fs::remove(out);
  std::string text = read(scene_with("[0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0]", "[]"));
  const std::string from = "arm: right", to = "arm: middle";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), to);
  write(path("middle_arm.yaml"), text);
  const CliRun r = plan_cli("-o " + out, path("middle_arm.yaml"));
  expect_rejected(r, 2, "arm", out);
  EXPECT_THAT(r.err, HasSubstr("middle_arm.yaml"));
  EXPECT_THAT(r.err, HasSubstr("'middle_arm' in "));
  EXPECT_THAT(r.err, HasSubstr("icub.yaml"));
}

// The searches run out of time: exit 3, and path.json lists the grasps tried, flagged, with no
// waypoints. A limit that does not bind gives the usual path, the flag false.
TEST(CliPlan, NoPathWithinTheTimeLimitWritesTheGraspsTriedAndExitsThree) {
  const std::string out = path("late_path.json");
  fs::remove(out);
  const CliRun r = plan_cli("--time-limit 1e-7 -o " + out);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_THAT(r.err, HasSubstr("no path"));
  EXPECT_THAT(r.err, HasSubstr("time limit"));
  ASSERT_TRUE(fs::exists(out));
  const auto j = nlohmann::json::parse(read(out));
  EXPECT_EQ(j["format"], "ugrasp.path/1");
  EXPECT_EQ(j["time_limit_reached"], true);
  EXPECT_TRUE(j["waypoints"].empty());
  EXPECT_TRUE(j["grasp_index"].is_null());
  ASSERT_FALSE(j["grasps_tried"].empty());
  for (const auto& t : j["grasps_tried"]) {
    EXPECT_EQ(t["reached"], false);
    if (t["goal_states"].get<int>() > 0) {
      EXPECT_THAT(t["outcome"].get<std::string>(), HasSubstr("no path within its time share"));
    }
  }
  EXPECT_EQ(j["parameters"]["time_limit"], 1e-7);

  const CliRun ok = plan_cli("--time-limit 5 --seed 7 --threads 2");
  ASSERT_EQ(ok.code, 0) << ok.err;
  const auto jo = nlohmann::json::parse(ok.out);
  EXPECT_EQ(jo["time_limit_reached"], false);
  EXPECT_FALSE(jo["waypoints"].empty());
}

}  // namespace
}  // namespace ugrasp::plan
