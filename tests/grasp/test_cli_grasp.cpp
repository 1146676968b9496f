// `ugrasp grasp` and `ugrasp grasp-check` through the built binary: grasps.json, determinism
// across thread counts, the single-estimate mode, and bad input (exit 2 naming the file and
// field, exit 3 with the counts, never a partial output file).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/cli_run.hpp"
#include "grasp_test_util.hpp"

namespace ugrasp::grasp {
namespace {

using ::testing::HasSubstr;
using ugrasp::test::CliRun;
namespace fs = std::filesystem;

const std::string kData = UGRASP_DATA_DIR;
const std::string kBox = kData + "/objects/box.yaml";
const std::string kScene = kData + "/scenes/box_front.yaml";

std::string path(const std::string& name) {
  return ugrasp::test::test_dir("ugrasp_cli_grasp") + "/" + name;
}
std::string read(const std::string& file) { return ugrasp::test::read_text(file); }
void write(const std::string& file, const std::string& text) {
  ugrasp::test::write_text(file, text);
}

// A synthetic cloud of the box at the scene's truth and its estimate, made once.
const std::string& particles() {
  static const std::string file = [] {
    const std::string cloud = path("cloud.ply"), out = path("particles.json");
    CliRun r =
        ugrasp::test::run_cli("synth --shape " + kBox +
                              " --pose -0.30,0.10,-0.1075,1,0,0,0 --viewpoint "
                              "-0.0564,-0.034,0.34685 --points 20 --sigma 0.005 --seed 3 -o " +
                              cloud);
    EXPECT_EQ(r.code, 0) << r.err;
    r = ugrasp::test::run_cli("estimate --shape " + kBox + " --cloud " + cloud +
                              " --viewpoint -0.0564,-0.034,0.34685 --seed 1 -o " + out);
    EXPECT_EQ(r.code, 0) << r.err;
    return out;
  }();
  return file;
}

CliRun grasp(const std::string& extra, const std::string& particles_file = particles(),
             const std::string& scene = kScene, const std::string& shape = kBox) {
  return ugrasp::test::run_cli("grasp --shape " + shape + " --particles " + particles_file +
                               " --scene " + scene + " " + extra);
}

TEST(CliGrasp, WritesRankedGraspsWithCountsAndTheReduction) {
  const std::string out = path("grasps.json");
  const CliRun r = grasp("--threads 2 -o " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(read(out));
  EXPECT_EQ(j["format"], "ugrasp.grasps/1");
  const auto& c = j["counts"];
  EXPECT_EQ(c["sampled"].get<int>(), 144);  // the paper's count for the box (Fig. 6)
  EXPECT_EQ(c["unreachable"].get<int>() + c["colliding"].get<int>() + c["scored"].get<int>(), 144);
  ASSERT_GT(c["scored"].get<int>(), 0);
  ASSERT_EQ(j["grasps"].size(), c["scored"].get<std::size_t>());
  EXPECT_EQ(j["reduction"]["strata"].get<int>(), 200);
  EXPECT_LE(j["reduction"]["representatives"].get<int>(), 200);  // duplicates merged
  EXPECT_GT(j["reduction"]["representatives"].get<int>(), 100);
  EXPECT_GT(j["reduction"]["input_particles"].get<int>(), 1000);
  EXPECT_NEAR(j["reduction"]["score_error_std_bound"].get<double>(), 0.5 / std::sqrt(200.0), 1e-12);
  const auto& chain = test::icub().chain("right_arm");
  double previous = 2.0;
  for (const auto& g : j["grasps"]) {
    const double score = g["score"];
    EXPECT_LE(score, previous);  // sorted
    previous = score;
    EXPECT_GE(score, 0.0);
    EXPECT_LE(score, 1.0 + 1e-12);
    EXPECT_EQ(score > 0, g["successes"].get<int>() > 0);
    const auto& a = g["approach"];
    EXPECT_NEAR(std::hypot(a[0].get<double>(), a[1].get<double>(), a[2].get<double>()), 1.0, 1e-9);
    ASSERT_EQ(g["arm_joints"].size(), 10u);
    robot::JointVector q(10);
    for (int k = 0; k < 10; ++k) q[k] = g["arm_joints"][k];
    EXPECT_TRUE(chain.is_feasible(q, 1e-9));
    // The arm joints put the palm at the hand pose (IK to 10 µm).
    const Pose tip = chain.tip_pose(q);
    const auto& hp = g["hand_pose"]["position"];
    EXPECT_LT((tip.translation - Vec3(hp[0], hp[1], hp[2])).norm(), 2e-5);
    EXPECT_TRUE(g["at_most_likely"].contains("failed_test"));
  }
}

// The same grasps.json with 1, 2 and 8 threads, byte for byte once the timing and the thread
// count are left out.
TEST(CliGrasp, SameOutputForAnyThreadCount) {
  std::vector<std::string> texts;
  for (const std::string threads : {"1", "2", "8"}) {
    const CliRun r = grasp("--threads " + threads);
    ASSERT_EQ(r.code, 0) << r.err;
    auto j = nlohmann::ordered_json::parse(r.out);
    EXPECT_GT(j["grasps"].size(), 0u);
    j.erase("timing");
    j["parameters"].erase("threads");
    texts.push_back(j.dump(1));
  }
  EXPECT_EQ(texts[0], texts[1]);
  EXPECT_EQ(texts[0], texts[2]);
}

TEST(CliGrasp, BestParticleModeScoresZeroOrOne) {
  const CliRun r = grasp("--mode best-particle");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["parameters"]["mode"], "best-particle");
  EXPECT_EQ(j["reduction"]["representatives"].get<int>(), 1);
  for (const auto& g : j["grasps"]) {
    const double s = g["score"];
    EXPECT_TRUE(s == 0.0 || s == 1.0);
    // At the best particle the score is the verdict of the simulation reported with it.
    EXPECT_EQ(s == 1.0, g["at_most_likely"]["success"].get<bool>());
  }
}

TEST(CliGrasp, GraspCheckAgreesWithTheSimulationAtTheMostLikelyPose) {
  const auto j = nlohmann::json::parse(grasp("").out);
  const auto& best = j["most_likely"];
  const auto csv = [](const nlohmann::json& pose) {
    std::string s;
    for (const auto& v : pose["position"]) s += std::to_string(v.get<double>()) + ",";
    for (const auto& v : pose["orientation"]) s += std::to_string(v.get<double>()) + ",";
    s.pop_back();
    return s;
  };
  int checked = 0;
  for (const auto& g : j["grasps"]) {
    if (checked == 3) break;
    const CliRun r =
        ugrasp::test::run_cli("grasp-check --shape " + kBox + " --object-pose " + csv(best) +
                              " --hand-pose " + csv(g["hand_pose"]) + " --scene " + kScene);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto c = nlohmann::json::parse(r.out);
    // std::to_string rounds to 1e-6: the verdict may only differ on a knife edge; compare the
    // first failed test, which is robust to that in these cases.
    EXPECT_EQ(c["success"], g["at_most_likely"]["success"]);
    EXPECT_EQ(c["failed_test"], g["at_most_likely"]["failed_test"]);
    ++checked;
  }
  EXPECT_GT(checked, 0);
  // 15 cm above the box: nothing to touch.
  const CliRun far = ugrasp::test::run_cli("grasp-check --shape " + kBox +
                                           " --object-pose -0.3,0.1,-0.1075,1,0,0,0 --hand-pose "
                                           "-0.3,0.1,0.2,0,1,0,0");
  ASSERT_EQ(far.code, 0) << far.err;
  EXPECT_EQ(nlohmann::json::parse(far.out)["failed_test"], "no contact");
}

// Bad input: exit 2, the message names the file and the field, no output file.
void expect_rejected(const CliRun& r, const std::string& out, const std::string& words) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(words));
  EXPECT_FALSE(fs::exists(out)) << out;
}

TEST(CliGrasp, BadParticlesFiles) {
  const auto original = nlohmann::json::parse(read(particles()));
  const std::string out = path("bad.json");
  {
    auto j = original;
    j["format"] = "ugrasp.grasps/1";
    write(path("p_format.json"), j.dump());
    expect_rejected(grasp("-o " + out, path("p_format.json")), out, "format");
  }
  {
    auto j = original;
    for (auto& p : j["particles"]) p["weight"] = p["weight"].get<double>() * 0.9;
    write(path("p_sum.json"), j.dump());
    expect_rejected(grasp("-o " + out, path("p_sum.json")), out, "weight");
  }
  {
    auto j = original;
    j["particles"][3]["weight"] = -0.01;
    write(path("p_negative.json"), j.dump());
    expect_rejected(grasp("-o " + out, path("p_negative.json")), out, "particles[3].weight");
  }
  expect_rejected(grasp("-o " + out, particles(), kScene, "box:0.05,0.035,0.085"), out,
                  "shape_description");
  expect_rejected(grasp("-o " + out + " --mode fancy"), out, "--mode");
  expect_rejected(grasp("-o " + out + " --representatives 0"), out, "--representatives");
  expect_rejected(grasp("-o " + out + " --mu 0"), out, "--mu");
  expect_rejected(grasp("-o " + out + " --timing-window 1.5"), out, "--timing-window");
  expect_rejected(grasp("-o " + out + " --closing sideways"), out, "--closing");
  expect_rejected(grasp("-o " + out + " --closing per-motor --stop-whole-finger"), out,
                  "--stop-whole-finger");
}

TEST(CliGrasp, BadScenesAndRobots) {
  const std::string out = path("bad.json");
  const std::string scene = read(kScene);
  const auto without_line = [&](const std::string& key) {
    std::string text;
    std::istringstream in(scene);
    for (std::string line; std::getline(in, line);)
      if (line.rfind(key, 0) != 0) text += line + "\n";
    return text;
  };
  // Scenes written next to the bundled one so that its relative paths resolve.
  const std::string dir = kData + "/scenes/";
  const std::string no_table = path("no_table.yaml"), no_robot = path("no_robot.yaml");
  std::string t = without_line("table:");
  std::string robot_abs = "robot: " + kData + "/robots/icub.yaml";
  const auto absolutise = [&](std::string text) {
    const auto replace = [&](const std::string& from, const std::string& to) {
      const auto at = text.find(from);
      if (at != std::string::npos) text.replace(at, from.size(), to);
    };
    replace("robot: ../robots/icub.yaml", robot_abs);
    replace("object: ../objects/box.yaml", "object: " + kBox);
    return text;
  };
  write(no_table, absolutise(t));
  expect_rejected(grasp("-o " + out, particles(), no_table), out, "table");
  write(no_robot, absolutise(without_line("robot:")));
  expect_rejected(grasp("-o " + out, particles(), no_robot), out, "robot");
  // A robot file whose hand has no grasp block.
  std::string robot_text, line;
  {
    std::istringstream in(read(kData + "/robots/icub.yaml"));
    bool skipping = false;
    while (std::getline(in, line)) {
      if (line == "    grasp:") {
        skipping = true;
        continue;
      }
      if (skipping && line.rfind("      ", 0) == 0) continue;
      skipping = false;
      robot_text += line + "\n";
    }
  }
  write(path("handless.yaml"), robot_text);
  std::string s = absolutise(scene);
  s.replace(s.find(robot_abs), robot_abs.size(), "robot: " + path("handless.yaml"));
  write(path("handless_scene.yaml"), s);
  expect_rejected(grasp("-o " + out, particles(), path("handless_scene.yaml")), out, "grasp");
  // An arm the robot does not have.
  std::string left = absolutise(scene);
  left.replace(left.find("arm: right"), 10, "arm: third");
  write(path("third_arm.yaml"), left);
  expect_rejected(grasp("-o " + out, particles(), path("third_arm.yaml")), out, "arm");
}

TEST(CliGrasp, NothingReachableExitsThreeWithTheCounts) {
  // The same distribution 2 m in front of the robot.
  auto j = nlohmann::json::parse(read(particles()));
  const auto shift = [](nlohmann::json& pose) {
    pose["position"][0] = pose["position"][0].get<double>() - 2.0;
  };
  for (auto& p : j["particles"]) shift(p);
  shift(j["best"]);
  write(path("far.json"), j.dump());
  const std::string out = path("far_grasps.json");
  const CliRun r = grasp("-o " + out, path("far.json"));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_THAT(r.err, HasSubstr("sampled 144, unreachable 144"));
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace ugrasp::grasp
