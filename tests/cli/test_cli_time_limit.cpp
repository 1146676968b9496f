// --time-limit on `estimate` and `grasp` (docs/hardening.md "Time limits"): a limit that binds
// stops the stage cleanly, writes what it has with "time_limit_reached": true and exits 3; a
// limit that does not bind gives the same output as no limit; a bad value exits 2 naming the
// option and writes nothing. `plan`'s are in tests/plan/test_cli_plan.cpp.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_run.hpp"

namespace ugrasp::time_limit_test {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using ::testing::HasSubstr;

const std::string kData = UGRASP_DATA_DIR;
const std::string kBox = kData + "/objects/box.yaml";
const std::string kScene = kData + "/scenes/box_front.yaml";
const std::string kViewpoint = " --viewpoint -0.0564,-0.034,0.34685";

std::string file(const std::string& name) { return test::test_dir("ugrasp_cli_time") + "/" + name; }

const std::string& cloud() {
  static const std::string f = [] {
    const std::string c = file("cloud.ply");
    const CliRun r = test::run_cli("synth --shape " + kBox + " --pose -0.30,0.10,-0.1075,1,0,0,0" +
                                   kViewpoint + " --points 20 --sigma 0.005 --seed 3 -o " + c);
    EXPECT_EQ(r.code, 0) << r.err;
    return c;
  }();
  return f;
}

std::string estimate(const std::string& extra) {
  return "estimate --shape " + kBox + " --cloud " + cloud() + kViewpoint + " --seed 1 " + extra;
}

nlohmann::ordered_json read_json(const std::string& f) {
  return nlohmann::ordered_json::parse(test::read_text(f));
}

// The JSON without what a clock or the option itself changes.
std::string without_timing(nlohmann::ordered_json j) {
  j.erase("timing");
  j.at("parameters").erase("time_limit");
  return j.dump(1);
}

TEST(CliTimeLimit, EstimateStopsAfterTheIterationThatSpendsIt) {
  const std::string out = file("late.json");
  const CliRun r = test::run_cli(estimate("--time-limit 1e-9 -o " + out));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_THAT(r.err, HasSubstr("time limit (1e-9 s) bound after iteration 1 of 35"));
  ASSERT_TRUE(fs::exists(out));
  const auto j = read_json(out);
  EXPECT_EQ(j["format"], "ugrasp.particles/1");
  EXPECT_EQ(j["time_limit_reached"], true);
  EXPECT_EQ(j["timing"]["iterations"].size(), 1u);
  EXPECT_EQ(j["parameters"]["time_limit"], 1e-9);
  // A usable set: particles whose weights sum to 1, which `grasp` reads.
  ASSERT_FALSE(j["particles"].empty());
  double sum = 0;
  for (const auto& p : j["particles"]) sum += p["weight"].get<double>();
  EXPECT_NEAR(sum, 1.0, 1e-9);
  EXPECT_GT(j["final_temperature"].get<double>(), 1.0);
  const CliRun g = test::run_cli("grasp --shape " + kBox + " --particles " + out + " --scene " +
                                 kScene + " --representatives 10 -o " + file("late_grasps.json"));
  EXPECT_NE(g.code, 2) << g.err;  // read as input; the coarse set may leave no grasp (3)
}

TEST(CliTimeLimit, EstimateWithALimitThatDoesNotBindIsUnchanged) {
  const CliRun plain = test::run_cli(estimate("--iterations 12 -o " + file("plain.json")));
  ASSERT_EQ(plain.code, 0) << plain.err;
  const CliRun generous =
      test::run_cli(estimate("--iterations 12 --time-limit 600 -o " + file("generous.json")));
  ASSERT_EQ(generous.code, 0) << generous.err;
  const auto j = read_json(file("generous.json"));
  EXPECT_EQ(j["time_limit_reached"], false);
  EXPECT_EQ(j["parameters"]["time_limit"], 600);
  EXPECT_EQ(without_timing(read_json(file("plain.json"))), without_timing(j));
}

const std::string& particles() {
  static const std::string f = [] {
    const std::string p = file("particles.json");
    const CliRun r = test::run_cli(estimate("-o " + p));
    EXPECT_EQ(r.code, 0) << r.err;
    return p;
  }();
  return f;
}

std::string grasp(const std::string& extra) {
  return "grasp --shape " + kBox + " --particles " + particles() + " --scene " + kScene +
         " --representatives 20 " + extra;
}

const std::string& grasps() {
  static const std::string f = [] {
    const std::string g = file("grasps.json");
    const CliRun r = test::run_cli(grasp("-o " + g));
    EXPECT_EQ(r.code, 0) << r.err;
    return g;
  }();
  return f;
}

TEST(CliTimeLimit, GraspWritesTheGraspsOfTheBlocksDone) {
  const std::string out = file("late_grasps.json");
  const CliRun r = test::run_cli(grasp("--time-limit 1e-9 -o " + out));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_THAT(r.err, HasSubstr("time limit (1e-9 s) bound"));
  ASSERT_TRUE(fs::exists(out));
  const auto j = read_json(out);
  EXPECT_EQ(j["format"], "ugrasp.grasps/1");
  EXPECT_EQ(j["time_limit_reached"], true);
  const auto& c = j["counts"];
  // Only the first block of 32 hand poses was examined.
  EXPECT_EQ(c["sampled"].get<int>() - c["not_examined"].get<int>(), 32);
  EXPECT_EQ(c["unreachable"].get<int>() + c["colliding"].get<int>() + c["scored"].get<int>(), 32);
  EXPECT_EQ(j["grasps"].size(), c["scored"].get<std::size_t>());
}

TEST(CliTimeLimit, GraspWithALimitThatDoesNotBindIsUnchanged) {
  const CliRun generous = test::run_cli(grasp("--time-limit 600 -o " + file("gen_grasps.json")));
  ASSERT_EQ(generous.code, 0) << generous.err;
  const auto j = read_json(file("gen_grasps.json"));
  EXPECT_EQ(j["time_limit_reached"], false);
  EXPECT_EQ(j["counts"]["not_examined"], 0);
  EXPECT_GT(j["grasps"].size(), 0u);
  EXPECT_EQ(without_timing(read_json(grasps())), without_timing(j));
}

TEST(CliTimeLimit, BadValuesExitTwoWithoutOutput) {
  int row = 0;
  for (const std::string value : {"-1", "0", "nan", "inf", "1e999", "abc", "100000"}) {
    for (const std::string stage : {"estimate", "grasp", "plan"}) {
      const std::string out = file("bad_" + std::to_string(row++) + ".json");
      std::string args = "--time-limit " + value + " -o " + out;
      if (stage == "estimate") args = estimate(args);
      if (stage == "grasp") args = grasp(args);
      if (stage == "plan")
        args = "plan --scene " + kScene + " --particles " + particles() + " --grasps " + grasps() +
               " " + args;
      SCOPED_TRACE(stage + " --time-limit " + value);
      const CliRun r = test::run_cli(args);
      EXPECT_EQ(r.code, 2) << r.err;
      EXPECT_THAT(r.err, ::testing::AnyOf(HasSubstr("--time-limit"), HasSubstr("time_limit")));
      EXPECT_FALSE(fs::exists(out));
    }
  }
}

}  // namespace
}  // namespace ugrasp::time_limit_test
