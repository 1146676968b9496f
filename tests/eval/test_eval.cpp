// `ugrasp eval` (include/ugrasp/eval/*.hpp, docs/eval.md): the statistics against textbook
// values, the scene generator's determinism and ranges, shards merged back into the unsharded
// run byte for byte (at another thread count), and bad input exiting 2 naming the option or
// file. Few, cheap scenes (box and ball, K = 10): the whole binary runs in seconds.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli/cli_run.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/eval/results.hpp"
#include "ugrasp/eval/scenes.hpp"

namespace ugrasp::eval {
namespace {

using test::read_text;
using test::run_cli;

const std::vector<EvalObject>& objects() {
  static const std::vector<EvalObject> o = load_eval_objects(
      std::string(UGRASP_DATA_DIR) + "/objects", {"box", "glue_stick", "ball", "horse"});
  return o;
}

// Wilson 5/10 = [0.2366, 0.7634]; 0/52 has the upper bound z^2 / (n + z^2); two-sided sign
// test 1 vs 9 = 22/1024, 5 vs 15 = 0.0414.
TEST(EvalStatistics, MatchTextbookValues) {
  EXPECT_NEAR(wilson_interval(5, 10).first, 0.236593, 1e-6);
  EXPECT_NEAR(wilson_interval(5, 10).second, 0.763407, 1e-6);
  const double z2 = 1.959963984540054 * 1.959963984540054;
  EXPECT_NEAR(wilson_interval(0, 52).second, z2 / (52 + z2), 1e-12);
  EXPECT_NEAR(wilson_interval(0, 52).first, 0.0, 1e-12);
  EXPECT_NEAR(sign_test_p(1, 9), 22.0 / 1024, 1e-15);
  EXPECT_NEAR(sign_test_p(15, 5), 0.0413895, 1e-7);
  EXPECT_DOUBLE_EQ(sign_test_p(0, 0), 1.0);
}

TEST(EvalShard, ParsesAndPartitions) {
  const Shard s = parse_shard("2/3", "--shard");
  EXPECT_EQ(s.k, 2);
  EXPECT_EQ(s.n, 3);
  // Every index in exactly one shard.
  for (int i = 0; i < 20; ++i) {
    int owners = 0;
    for (int k = 1; k <= 3; ++k) owners += in_shard(i, {k, 3});
    EXPECT_EQ(owners, 1) << i;
  }
  EXPECT_TRUE(in_shard(4, s));
  EXPECT_FALSE(in_shard(3, s));
  for (const char* bad : {"0/2", "3/2", "x/y", "1", "1/0", "-1/2", "1/2/3", ""})
    EXPECT_THROW(parse_shard(bad, "--shard"), InputError) << bad;
}

// A scene depends on (seed, index) only: made alone or after others, the same cloud; another
// seed or index gives another. Over 120 scenes the clouds are within the protocol's ranges and
// the objects rest on the table (lowest point at the table top).
TEST(EvalScenes, DeterminedBySeedAndIndexWithinRanges) {
  const Scene a = make_scene(objects(), 7, 5);
  (void)make_scene(objects(), 7, 4);
  const Scene b = make_scene(objects(), 7, 5);
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  for (std::size_t i = 0; i < a.cloud.size(); ++i) EXPECT_EQ(a.cloud[i], b.cloud[i]);
  EXPECT_EQ(a.truth.translation, b.truth.translation);
  EXPECT_EQ(a.object, 1);  // 5 % 4: glue_stick
  const Scene c = make_scene(objects(), 8, 5);
  EXPECT_NE(a.truth.translation, c.truth.translation);
  const Scene d = make_scene(objects(), 7, 9);  // same object, another index
  EXPECT_NE(a.truth.translation, d.truth.translation);

  const SceneOptions opt;
  int min_points = 100, max_points = 0;
  for (int i = 0; i < 120; ++i) {
    const Scene s = make_scene(objects(), 2014, i);
    EXPECT_EQ(s.object, i % 4);
    EXPECT_EQ(int(s.cloud.size()), s.points);
    EXPECT_GE(s.points, 8);
    EXPECT_LE(s.points, 25);
    min_points = std::min(min_points, s.points);
    max_points = std::max(max_points, s.points);
    EXPECT_GE(s.sigma, 0.002);
    EXPECT_LE(s.sigma, 0.008);
    EXPECT_LE(s.outliers, int(std::lround(0.15 * s.points)));
    EXPECT_GE(s.truth.translation.x(), -0.36);
    EXPECT_LE(s.truth.translation.y(), 0.2);
    // Resting: the object's lowest vertex of its bounding box (box, cylinder: exact) is on the
    // table top; the ball's centre is its radius above.
    if (s.object == 2) {
      EXPECT_NEAR(s.truth.translation.z(), -0.15 + 0.02, 1e-9);
    }
    if (s.object == 0) {
      const Eigen::AlignedBox3d bb = std::get<Box>(objects()[0].shape).bounding_box();
      double low = 1e9;
      for (int k = 0; k < 8; ++k)
        low = std::min(low, (s.truth * bb.corner(Eigen::AlignedBox3d::CornerType(k))).z());
      EXPECT_NEAR(low, opt.workspace.table_top(), 1e-9) << i;
    }
  }
  EXPECT_LE(min_points, 9);  // the whole range is used
  EXPECT_GE(max_points, 24);
}

TEST(EvalScenes, UnknownObjectIsInputError) {
  try {
    load_eval_objects(std::string(UGRASP_DATA_DIR) + "/objects", {"box", "cube"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--objects"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cube"), std::string::npos);
  }
}

// The runs the CLI tests share, made once: 3 scenes (box, ball, box) unsharded with 2 threads, and
// as shards 1/2 and 2/2 with 1 thread, merged.
struct Runs {
  std::string dir, full, s1, s2, merged, only1;
  bool ok = false;
};
const Runs& runs() {
  static const Runs r = [] {
    Runs x;
    x.dir = test::test_dir("ugrasp_eval");
    x.full = x.dir + "/full";
    x.s1 = x.dir + "/s1";
    x.s2 = x.dir + "/s2";
    x.merged = x.dir + "/merged";
    x.only1 = x.dir + "/only1";
    const std::string common =
        " --quiet --scenes 3 --seed 11 --objects box,ball --representatives 10";
    x.ok = run_cli("eval" + common + " --threads 2 -o " + x.full).code == 0 &&
           run_cli("eval" + common + " --threads 1 --shard 1/2 -o " + x.s1).code == 0 &&
           run_cli("eval" + common + " --threads 1 --shard 2/2 -o " + x.s2).code == 0 &&
           run_cli("eval --merge " + x.s2 + " " + x.s1 + " -o " + x.merged).code == 0 &&
           run_cli("eval --merge " + x.s1 + " -o " + x.only1).code == 0;
    return x;
  }();
  return r;
}

// rows.csv without its six timing columns (the last ones).
std::string without_timings(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  while (std::getline(in, line)) {
    for (int k = 0; k < 6; ++k) line.erase(line.rfind(','));
    out += line + "\n";
  }
  return out;
}

TEST(EvalCli, ShardsMergeToTheUnshardedRun) {
  const Runs& r = runs();
  ASSERT_TRUE(r.ok);
  const std::string agg = read_text(r.full + "/aggregate.json");
  ASSERT_FALSE(agg.empty());
  EXPECT_EQ(agg, read_text(r.merged + "/aggregate.json"));
  EXPECT_EQ(without_timings(read_text(r.full + "/rows.csv")),
            without_timings(read_text(r.merged + "/rows.csv")));
  // The mutation: one shard alone is not the whole run.
  EXPECT_NE(agg, read_text(r.only1 + "/aggregate.json"));

  const auto j = nlohmann::json::parse(agg);
  EXPECT_EQ(j["all"]["scenes"], 3);
  EXPECT_EQ(j["per_object"]["box"]["scenes"], 2);
  EXPECT_EQ(j["per_object"]["ball"]["scenes"], 1);
  const auto& rob = j["all"]["methods"]["robust"];
  const int k = rob["successes"];
  EXPECT_NEAR(double(rob["wilson95"][1]), wilson_interval(k, 3).second, 1e-15);
  int binned = 0;
  for (const auto& b : j["success_vs_points"]) binned += int(b["scenes"]);
  EXPECT_EQ(binned, 3);
  // The ICP baseline is a method with its rate, interval and pose error next to the particles'.
  const auto& icp = j["all"]["methods"]["icp"];
  EXPECT_EQ(icp["scenes"], 3);
  EXPECT_NEAR(double(icp["wilson95"][1]), wilson_interval(int(icp["successes"]), 3).second, 1e-15);
  EXPECT_GT(double(j["all"]["icp_pose_error"]["translation_m"]["median"]), 0.0);
  EXPECT_LT(double(j["all"]["icp_pose_error"]["translation_m"]["median"]), 0.1);
  EXPECT_TRUE(j["all"]["paired_icp"].contains("icp_only"));
  EXPECT_NE(read_text(r.merged + "/results.md").find("ICP (95 % Wilson)"), std::string::npos);
  // Rows: in index order, the scenes' own point counts, errors in a plausible range (the ball's
  // rotation error is 0: isotropic).
  const auto rows = nlohmann::json::parse(read_text(r.merged + "/rows.json"))["rows"];
  ASSERT_EQ(rows.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(rows[i]["index"], i);
    const Scene s = make_scene(
        load_eval_objects(std::string(UGRASP_DATA_DIR) + "/objects", {"box", "ball"}), 11, i);
    EXPECT_EQ(rows[i]["points"], s.points);
    EXPECT_LT(double(rows[i]["translation_error"]), 0.05);
    if (i % 2 == 1) {
      EXPECT_EQ(double(rows[i]["rotation_error"]), 0.0);
      EXPECT_EQ(double(rows[i]["icp_rotation_error"]), 0.0);
    }
    EXPECT_GE(int(rows[i]["icp_iterations"]), 1);
    EXPECT_GT(double(rows[i]["icp_translation_error"]), 0.0);
    EXPECT_TRUE(rows[i]["methods"].contains("icp"));
  }
  for (const char* f :
       {"rows.csv", "timing.json", "results.md", "success_vs_points.png", "time_per_stage.png"})
    EXPECT_TRUE(std::filesystem::exists(r.merged + "/" + f)) << f;
}

void expect_exit2(const std::string& args, const std::string& names) {
  const auto res = run_cli(args);
  EXPECT_EQ(res.code, 2) << args << "\n" << res.err;
  EXPECT_NE(res.err.find(names), std::string::npos) << args << "\n" << res.err;
}

TEST(EvalCli, BadInputExits2NamingTheOptionOrFile) {
  const std::string o = " -o " + test::test_dir("ugrasp_eval") + "/bad";
  expect_exit2("eval --shard 0/2" + o, "--shard");
  expect_exit2("eval --shard 3/2" + o, "--shard");
  expect_exit2("eval --shard x/y" + o, "--shard");
  expect_exit2("eval --scenes 0" + o, "--scenes");
  expect_exit2("eval --objects box,cube" + o, "cube");
  expect_exit2("eval --representatives 0" + o, "--representatives");
  EXPECT_FALSE(std::filesystem::exists(test::test_dir("ugrasp_eval") + "/bad"));

  const std::string empty = test::test_dir("ugrasp_eval") + "/empty";
  std::filesystem::create_directories(empty);
  expect_exit2("eval --merge " + empty + o, empty + "/rows.json");
  expect_exit2("eval --merge " + empty + "/nope" + o, empty + "/nope");

  const Runs& r = runs();
  ASSERT_TRUE(r.ok);
  expect_exit2("eval --merge " + r.s1 + " " + r.s1 + o, "shards");
  expect_exit2("eval --merge " + r.s1 + " --seed 3" + o, "--seed");
  // A run with other parameters: s2's file with another seed.
  const std::string other = test::test_dir("ugrasp_eval") + "/other";
  std::filesystem::create_directories(other);
  std::string text = read_text(r.s2 + "/rows.json");
  const auto at = text.find("\"seed\": 11");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 10, "\"seed\": 12");
  test::write_text(other + "/rows.json", text);
  expect_exit2("eval --merge " + r.s1 + " " + other + o, other + "/rows.json: parameters");
  // The full run has shard count 1, the shard 2.
  expect_exit2("eval --merge " + r.s1 + " " + r.full + o, "shard_count");
}

}  // namespace
}  // namespace ugrasp::eval
