// `ugrasp run`: the stages chained over one scene. The chain is the sub-commands themselves, so the
// files it writes must be the ones the commands write one by one; bad input must leave nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_run.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using ugrasp::test::read_text;
using ugrasp::test::run_cli;
using ugrasp::test::test_dir;
using ugrasp::test::write_text;

namespace {

const std::string kScene = std::string(UGRASP_DATA_DIR) + "/scenes/glue_stick_front.yaml";
const std::string kObject = std::string(UGRASP_DATA_DIR) + "/objects/glue_stick.yaml";

// The demo's cloud: the glue stick at the scene's truth pose seen from the iCub's left eye.
const std::string& glue_cloud() {
  static const std::string path = [] {
    const std::string p = test_dir("ugrasp_run") + "/glue.ply";
    const auto r =
        run_cli("synth --shape '" + kObject +
                "' --pose -0.30,0.10,-0.10,1,0,0,0 --viewpoint -0.0564,-0.034,0.34685 --points 18 "
                "--sigma 0.005 --outliers 0.1 --bias view,2 --seed 1 -o '" +
                p + "'");
    EXPECT_EQ(r.code, 0) << r.err;
    return p;
  }();
  return path;
}

json read_json(const std::string& path) { return json::parse(read_text(path)); }

// Everything in `dir` whose name contains ".tmp." (a staging directory left behind).
int leftovers(const std::string& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) ++n;
  return n;
}

TEST(CliRun, ChainsTheStagesAndWritesWhatTheCommandsWrite) {
  const std::string out = test_dir("ugrasp_run") + "/chain";
  const auto r =
      run_cli("run '" + kScene + "' --cloud '" + glue_cloud() + "' --seed 3 -o '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f :
       {"cloud.ply", "particles.json", "particles.ply", "grasps.json", "path.json", "summary.json"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  EXPECT_EQ(leftovers(test_dir("ugrasp_run")), 0);

  const json s = read_json(out + "/summary.json");
  EXPECT_EQ(s["format"], "ugrasp.run/1");
  ASSERT_EQ(s["stages"].size(), 3u);  // no camera in this scene: the cloud was given
  EXPECT_EQ(s["stages"][0]["stage"], "estimate");
  EXPECT_EQ(s["stages"][1]["stage"], "grasp");
  EXPECT_EQ(s["stages"][2]["stage"], "plan");
  EXPECT_TRUE(s["complete"].get<bool>());
  double sum = 0;
  for (const auto& st : s["stages"]) {
    EXPECT_EQ(st["exit_code"], 0);
    EXPECT_GT(st["seconds"].get<double>(), 0.0);
    sum += st["seconds"].get<double>();
  }
  EXPECT_GE(s["total_seconds"].get<double>(), sum);

  // The summary agrees with the stage files.
  const json particles = read_json(out + "/particles.json");
  const json grasps = read_json(out + "/grasps.json");
  const json path = read_json(out + "/path.json");
  EXPECT_EQ(s["estimate"]["particles"].get<std::size_t>(), particles["particles"].size());
  EXPECT_EQ(s["ready_to_grasp"], particles["ready_to_grasp"]);
  EXPECT_EQ(s["grasp"]["best"]["score"], grasps["grasps"][0]["score"]);
  EXPECT_EQ(s["plan"]["waypoints"].get<std::size_t>(), path["waypoints"].size());
  EXPECT_EQ(s["plan"]["grasp_index"], path["grasp_index"]);
  // The files refer to each other by the names they have in the output directory.
  EXPECT_EQ(particles["parameters"]["cloud"], "cloud.ply");
  EXPECT_EQ(grasps["parameters"]["particles"], "particles.json");

  // The same commands typed one by one, in a directory of their own, give the same results.
  const std::string by_hand = test_dir("ugrasp_run") + "/by_hand";
  fs::create_directories(by_hand);
  fs::copy_file(glue_cloud(), by_hand + "/cloud.ply", fs::copy_options::overwrite_existing);
  ASSERT_EQ(
      run_cli("estimate --shape '" + kObject + "' --cloud cloud.ply -o particles.json --seed 3",
              by_hand)
          .code,
      0);
  ASSERT_EQ(run_cli("grasp --shape '" + kObject + "' --particles particles.json --scene '" +
                        kScene + "' -o grasps.json --seed 3",
                    by_hand)
                .code,
            0);
  const json p2 = read_json(by_hand + "/particles.json");
  const json g2 = read_json(by_hand + "/grasps.json");
  EXPECT_EQ(p2["particles"], particles["particles"]);
  EXPECT_EQ(g2["grasps"], grasps["grasps"]);
}

TEST(CliRun, FromARecordedPairWithPictures) {
  // The rendered ball pair (data/scenes/ball_front): the cloud stage runs, and the pictures are
  // drawn over the left image.
  const std::string out = test_dir("ugrasp_run") + "/ball";
  const auto r = run_cli("run '" + std::string(UGRASP_DATA_DIR) +
                         "/scenes/ball_front/scene.yaml' --seed 1 -o '" + out + "'");
  ASSERT_TRUE(r.code == 0 || r.code == 3) << r.err;
  const json s = read_json(out + "/summary.json");
  ASSERT_GE(s["stages"].size(), 2u);
  EXPECT_EQ(s["stages"][0]["stage"], "cloud");
  EXPECT_EQ(s["stages"][0]["exit_code"], 0);
  const json cloud = read_json(out + "/cloud.json");
  EXPECT_GE(cloud["counts"]["points"].get<int>(), 8);
  EXPECT_EQ(s["cloud"]["counts"]["points"], cloud["counts"]["points"]);
  EXPECT_TRUE(fs::exists(out + "/debug/matches.png"));
  ASSERT_FALSE(s["pictures"].empty());
  for (const auto& p : s["pictures"]) {
    const std::string png = read_text(out + "/" + p.get<std::string>());
    ASSERT_GT(png.size(), 1000u) << p;
    EXPECT_EQ(png.substr(1, 3), "PNG") << p;
  }
  // The particles picture is the left image's size (PNG IHDR: width and height, big-endian).
  const std::string png = read_text(out + "/particles.png");
  const auto be32 = [&](std::size_t at) {
    return (unsigned(std::uint8_t(png[at])) << 24) | (unsigned(std::uint8_t(png[at + 1])) << 16) |
           (unsigned(std::uint8_t(png[at + 2])) << 8) | unsigned(std::uint8_t(png[at + 3]));
  };
  EXPECT_EQ(be32(16), 640u);
  EXPECT_EQ(be32(20), 480u);
}

TEST(CliRun, ConfigOptionsReachTheirStages) {
  const std::string dir = test_dir("ugrasp_run");
  const std::string cfg = dir + "/config.yaml";
  write_text(cfg,
             "format: ugrasp.run_config/1\n"
             "estimate: {iterations: 20, sigma: 0.006}\n"
             "grasp: {representatives: 40, mode: best-particle}\n"
             "plan: {planner: rrtconnect}\n");
  const std::string out = dir + "/configured";
  const auto r = run_cli("run '" + kScene + "' --cloud '" + glue_cloud() + "' --config '" + cfg +
                         "' -o '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json p = read_json(out + "/particles.json");
  EXPECT_EQ(p["parameters"]["iterations"], 20);
  EXPECT_DOUBLE_EQ(p["parameters"]["sigma"].get<double>(), 0.006);
  const json g = read_json(out + "/grasps.json");
  EXPECT_EQ(g["parameters"]["mode"], "best-particle");
  const json path = read_json(out + "/path.json");
  EXPECT_EQ(path["parameters"]["planner"], "rrtconnect");
  const json s = read_json(out + "/summary.json");
  EXPECT_EQ(s["config"], cfg);
}

TEST(CliRun, NoSolutionStopsTheChainAndKeepsWhatWasMade) {
  // A reach planner given 1 ms finds no path (exit 3); what came before it is kept, and path.json
  // lists the grasps tried, flagged.
  const std::string dir = test_dir("ugrasp_run");
  const std::string cfg = dir + "/no_path.yaml";
  write_text(cfg, "plan: {time-limit: 0.001}\n");
  const std::string out = dir + "/stopped";
  const auto r = run_cli("run '" + kScene + "' --cloud '" + glue_cloud() + "' --config '" + cfg +
                         "' -o '" + out + "'");
  ASSERT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("no solution"), std::string::npos) << r.err;
  const json s = read_json(out + "/summary.json");
  EXPECT_FALSE(s["complete"].get<bool>());
  EXPECT_EQ(s["stopped_at"], "plan");
  EXPECT_EQ(s["stages"].back()["exit_code"], 3);
  EXPECT_NE(s["stages"].back()["no_solution"].get<std::string>().find("no path"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(out + "/particles.json"));
  EXPECT_TRUE(fs::exists(out + "/grasps.json"));
  EXPECT_EQ(read_json(out + "/path.json")["time_limit_reached"], true);
  EXPECT_TRUE(read_json(out + "/path.json")["waypoints"].empty());
}

TEST(CliRun, PairWithTooFewPointsIsNoSolutionNotBadInput) {
  // The box of box_placement_7 rendered without print: plain cardboard faces give 2 points,
  // fewer than the estimate needs. The pair is not bad input: exit 3 at the cloud stage, the
  // cloud kept. (The shipped box is printed on every face; its pair gives 18 points.)
  const std::string dir = test_dir("ugrasp_run") + "/plain_box";
  fs::create_directories(dir);
  const std::string data = UGRASP_DATA_DIR;
  write_text(dir + "/box.yaml",
             "format: ugrasp.object/1\nname: box\nshape: {type: box, size: [0.055, 0.035, "
             "0.085]}\ntexture: {color: [0.78, 0.62, 0.42]}\n");
  std::string scene = read_text(data + "/scenes/box_placement_7/render.yaml");
  const auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = scene.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    scene.replace(at, from.size(), to);
  };
  replace("robot: ../../robots/icub.yaml", "robot: " + data + "/robots/icub.yaml");
  replace("object: ../../objects/box.yaml", "object: " + dir + "/box.yaml");
  write_text(dir + "/render.yaml", scene);
  ASSERT_EQ(run_cli("render --scene '" + dir + "/render.yaml' -o '" + dir + "/pair' --seed 1").code,
            0);
  const std::string out = test_dir("ugrasp_run") + "/too_few";
  const auto r = run_cli("run '" + dir + "/pair/scene.yaml' --no-pictures -o '" + out + "'");
  ASSERT_EQ(r.code, 3) << r.err;
  const json s = read_json(out + "/summary.json");
  EXPECT_EQ(s["stopped_at"], "cloud");
  EXPECT_NE(s["stages"].back()["no_solution"].get<std::string>().find("too few points: 2"),
            std::string::npos)
      << s["stages"].back().dump();
  EXPECT_TRUE(fs::exists(out + "/cloud.ply"));
  EXPECT_FALSE(fs::exists(out + "/particles.json"));
}

TEST(CliRun, BadInputExitsTwoNamingTheCulpritAndLeavesNothing) {
  const std::string dir = test_dir("ugrasp_run") + "/bad";
  fs::create_directories(dir);
  const auto config = [&](const std::string& name, const std::string& text) {
    write_text(dir + "/" + name, text);
    return dir + "/" + name;
  };
  struct Case {
    std::string args, expect;
  };
  const std::string base =
      "run '" + kScene + "' --cloud '" + glue_cloud() + "' -o '" + dir + "/out'";
  const std::vector<Case> cases = {
      {base + " --config '" + config("a.yaml", "estimat: {sigma: 1}\n") + "'",
       "unknown key 'estimat'"},
      {base + " --config '" + config("b.yaml", "estimate: {sigmaa: 0.004}\n") + "'",
       "estimate.sigmaa: unknown option (allowed: "},
      {base + " --config '" + config("c.yaml", "estimate: {cloud: x.ply}\n") + "'",
       "estimate.cloud: set by ugrasp run itself"},
      {base + " --config '" + config("d.yaml", "estimate: [1, 2\n") + "'", "not YAML"},
      {base + " --config '" + config("e.yaml", "estimate: {sigma: -1}\n") + "'", "--sigma"},
      {base + " --config '" + config("f.yaml", "format: other/1\n") + "'", "format"},
      {"run '" + kScene + "' -o '" + dir + "/out'", "camera: missing"},
      {"run '" + kScene + "' --cloud '" + dir + "/none.ply' -o '" + dir + "/out'", "none.ply"},
      {"run '" + dir + "/no_scene.yaml' --cloud '" + glue_cloud() + "' -o '" + dir + "/out'",
       "no_scene.yaml"},
      {"run '" + kScene + "' --cloud '" + glue_cloud() + "' -o '" + dir + "/no/such/out'",
       "parent directory"},
  };
  for (const auto& c : cases) {
    const auto r = run_cli(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir + "/out")) << c.args;
    EXPECT_EQ(leftovers(dir), 0) << c.args;
  }
}

}  // namespace
