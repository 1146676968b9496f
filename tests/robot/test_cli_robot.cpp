// `ugrasp fk` and `ugrasp ik` through the built binary (UGRASP_CLI): output, exit codes 0/2/3.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_run.hpp"
#include "robot_test_util.hpp"
#include "ugrasp/robot/ik.hpp"

namespace ugrasp::robot {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ugrasp::test::CliRun;

CliRun run(const std::string& args) { return ugrasp::test::run_cli(args); }

const std::string kRobot = "--robot " + test::icub_path();

TEST(CliFk, HomePostureInDegrees) {
  const CliRun r =
      run("fk " + kRobot + " --chain right_arm --degrees --joints 0,0,0,-30,30,0,45,0,0,0");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "ugrasp.fk/1");
  EXPECT_NEAR(j["position"][0].get<double>(), -0.30433, 5e-6);
  EXPECT_NEAR(j["position"][1].get<double>(), 0.20234, 5e-6);
  EXPECT_NEAR(j["position"][2].get<double>(), 0.02591, 5e-6);
  ASSERT_EQ(j["orientation"].size(), 4u);
  EXPECT_EQ(j["joints"][3].get<double>(), -30.0);  // echoed as typed
  EXPECT_FALSE(j.contains("frames"));
}

TEST(CliFk, AllFramesAndDefaultRobot) {
  // Without --robot the bundled model is used.
  const CliRun r = run("fk --chain left_eye --joints 0,0,0,0,0,0,0,0,0 --all");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["frames"].size(), 10u);  // base, 8 links, tip
  EXPECT_EQ(j["frames"][0]["name"], "base");
  EXPECT_EQ(j["frames"][8]["name"], "left_eye_pan");
  EXPECT_EQ(j["frames"][9]["name"], "tip");
  EXPECT_NEAR(j["position"][1].get<double>(), -0.034, 1e-9);
  EXPECT_NEAR(j["position"][2].get<double>(), 0.34685, 5e-6);
}

TEST(CliFk, FingerChain) {
  const CliRun r =
      run("fk " + kRobot + " --chain right_hand.index --degrees --joints 0,10,0,0,0,0,0,0,0");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["reference_frame"], "palm");
  EXPECT_NEAR(j["position"][0].get<double>(), 0.08151, 1e-5);
  EXPECT_NEAR(j["position"][1].get<double>(), -0.03372, 1e-5);
}

TEST(CliFk, BadInputExitsTwo) {
  CliRun r = run("fk " + kRobot + " --chain right_arm --joints 0,0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("takes 10 joint values"));
  r = run("fk " + kRobot + " --chain right_arm --joints 0,0,0,0,0.5,0,x,0,0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("value 7 ('x') is not a number"));
  // Outside the limits: exit 2 naming the joint, or --clamp with a warning.
  r = run("fk " + kRobot + " --chain right_arm --joints 0,0,0,0,0.5,0,0,0,0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("joint 7 (elbow) = 0 rad is outside"));
  EXPECT_TRUE(r.out.empty());
  r = run("fk " + kRobot + " --chain right_arm --clamp --joints 0,0,0,0,0.5,0,0,0,0,0");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("clamped"));
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["joints"][6].get<double>(), 5.5 * test::kDeg, 1e-15);
  EXPECT_EQ(j["warnings"].size(), 1u);
  // --ignore-limits: the all-zero reference posture of docs/design.md "iCub facts" (elbow 0 < 5.5
  // deg).
  r = run("fk " + kRobot + " --chain right_arm --ignore-limits --joints 0,0,0,0,0,0,0,0,0,0");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("used as given"));
  const auto z = nlohmann::json::parse(r.out);
  EXPECT_NEAR(z["position"][0].get<double>(), -0.01082, 5e-6);
  EXPECT_NEAR(z["position"][1].get<double>(), 0.08414, 5e-6);
  EXPECT_NEAR(z["position"][2].get<double>(), -0.18078, 5e-6);
  r = run("fk " + kRobot +
          " --chain right_arm --ignore-limits --clamp --joints 0,0,0,0,0,0,0,0,0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--clamp: and --ignore-limits exclude each other"));
  EXPECT_THAT(r.err, Not(HasSubstr("warning")));  // rejected before any joint is looked at
  r = run("fk --robot " + std::string(UGRASP_DATA_DIR) + " --chain right_arm --joints 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("not a regular file"));
  r = run("fk " + kRobot + " --chain right_leg --joints 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("no chain 'right_leg'"));
  r = run("fk --robot /nonexistent.yaml --chain right_arm --joints 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("/nonexistent.yaml: cannot read"));
  const std::string bad = testing::TempDir() + "ugrasp_bad_robot.yaml";
  std::ofstream(bad) << "format: ugrasp.robot/1\nname: x\nangle_unit: deg\nchains: {a: {}}\n";
  r = run("fk --robot " + bad + " --chain a --joints 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("chains.a.joints: missing"));
  r = run("fk " + kRobot + " --chain right_arm");
  EXPECT_EQ(r.code, 2);  // --joints is required
}

TEST(CliIk, SolutionsVerifyByFk) {
  const auto& chain = test::icub().chain("right_arm");
  const Pose target = chain.tip_pose(test::degrees({5, 0, 10, -40, 40, 10, 60, 0, -10, 0}));
  char pose[256];
  std::snprintf(pose, sizeof pose, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g",
                target.translation.x(), target.translation.y(), target.translation.z(),
                target.rotation.w(), target.rotation.x(), target.rotation.y(), target.rotation.z());
  const std::string out_file = testing::TempDir() + "ugrasp_ik_out.json";
  std::filesystem::remove(out_file);
  const CliRun r = run("ik " + kRobot + " --chain right_arm --solutions 3 --seed 5 --pose " + pose +
                       " -o " + out_file);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  std::ifstream in(out_file);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["format"], "ugrasp.ik/1");
  ASSERT_EQ(j["solutions"].size(), 3u);
  for (const auto& s : j["solutions"]) {
    ASSERT_EQ(s["joints"].size(), 10u);
    JointVector q(10);
    for (int k = 0; k < 10; ++k) q[k] = s["joints"][k].get<double>();
    EXPECT_TRUE(chain.is_feasible(q));
    const Pose got = chain.tip_pose(q);
    EXPECT_LT((got.translation - target.translation).norm(), 1e-5);
    EXPECT_LT(rotation_angle(got.rotation, target.rotation), 1e-4);
    EXPECT_LE(s["position_error"].get<double>(), 1e-5);
    EXPECT_LE(s["orientation_error"].get<double>(), 1e-4);
  }
  // Same seed: the same bytes.
  const CliRun again =
      run("ik " + kRobot + " --chain right_arm --solutions 3 --seed 5 --pose " + std::string(pose));
  std::ifstream in2(out_file);
  const std::string first((std::istreambuf_iterator<char>(in2)), {});
  EXPECT_EQ(again.out, first);
}

TEST(CliIk, NonUnitQuaternionIsNormalisedAndDegreesWork) {
  // The home palm pose with its quaternion scaled by 3.
  const CliRun r =
      run("ik " + kRobot +
          " --chain right_arm --degrees --pose "
          "-0.30433267,0.20234158,0.02591321,-0.11745408,0.43212786,2.36919487,-1.78504502");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["target"]["orientation"][0].get<double>(), -0.03915136, 1e-8);
  EXPECT_EQ(j["angle_unit"], "deg");
  EXPECT_LT(j["solutions"][0]["position_error"].get<double>(), 1e-5);
  for (const auto& v : j["solutions"][0]["joints"]) EXPECT_LT(std::abs(v.get<double>()), 161.0);
}

TEST(CliIk, UnreachableExitsThree) {
  CliRun r = run("ik " + kRobot + " --chain right_arm --pose -1.0,0.11,0.17,1,0,0,0");
  EXPECT_EQ(r.code, 3);
  EXPECT_THAT(r.err, HasSubstr("unreachable"));
  EXPECT_TRUE(r.out.empty());
  r = run("ik " + kRobot + " --chain right_arm --pose 0.25,0,-0.25,1,0,0,0");
  EXPECT_EQ(r.code, 3);
  EXPECT_THAT(r.err, HasSubstr("unreachable: no joint solution"));
}

TEST(CliIk, BadInputExitsTwo) {
  CliRun r = run("ik " + kRobot + " --chain right_arm --pose -0.3,0.2,0.0,0,0,0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--pose: quaternion"));
  r = run("ik " + kRobot + " --chain right_arm --pose -0.3,0.2,0.0,1,0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("expected 7"));
  r = run("ik " + kRobot + " --chain right_arm --solutions 0 --pose -0.3,0.2,0.0,1,0,0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--solutions"));
  r = run("ik " + kRobot + " --chain right_arm --seed -1 --pose -0.3,0.2,0.0,1,0,0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--seed: '-1' is not a whole number"));
  r = run("ik " + kRobot +
          " --chain right_arm --attempts 99999999999999999999999 --pose 0,0,0,1,0,0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("out of range"));
  r = run("ik " + kRobot + " --chain right_arm --initial 0,0 --pose -0.3,0.2,0.0,1,0,0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--initial"));
  r = run("ik " + kRobot +
          " --chain right_arm --degrees --initial 0,0,0,-30,30,0,2,0,0,0 --pose "
          "-0.3,0.2,0.0,1,0,0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--initial: joint 7 (elbow) = 2 deg is outside [5.5 deg, 106 deg]"));
  r = run("ik " + kRobot + " --chain right_arm --solutions 1001 --pose -0.3,0.2,0.0,1,0,0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--solutions: '1001' is out of range (1..1000)"));
}

}  // namespace
}  // namespace ugrasp::robot
