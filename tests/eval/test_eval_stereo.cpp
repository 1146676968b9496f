// `ugrasp eval --stereo` (include/ugrasp/eval/stereo_scene.hpp, docs/eval.md "Stereo clouds"):
// four scenes of seed 2014 (box, glue stick, ball, horse) rendered through the iCub's eyes and
// turned into clouds by the perception chain. The poses are make_scene's; the clouds have points
// on the true surface (median distance < 1 cm for most); a scene under 8 points is a "too few
// points" row, counted in the aggregate; the rows do not depend on the thread count and two
// shards merge into the unsharded run. The suite name carries "Slow": the sanitizer stage of
// .ci/run leaves it out (14 renders, ~35 s in Release).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli/cli_run.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/eval/results.hpp"
#include "ugrasp/eval/stereo_scene.hpp"
#include "ugrasp/render/camera.hpp"
#include "ugrasp/render/renderer.hpp"
#include "ugrasp/robot/model.hpp"

// Its own namespace: a unity build puts this file in one unit with test_eval.cpp.
namespace ugrasp::eval::stereo_test {
namespace {

using test::read_text;
using test::run_cli;

constexpr int kScenes = 4;
constexpr std::uint64_t kSeed = 2014;

const std::vector<EvalObject>& objects() {
  static const std::vector<EvalObject> o = load_eval_objects(
      std::string(UGRASP_DATA_DIR) + "/objects", {"box", "glue_stick", "ball", "horse"});
  return o;
}

const robot::RobotModel& icub() {
  static const robot::RobotModel m =
      robot::load_robot_model(std::string(UGRASP_DATA_DIR) + "/robots/icub.yaml");
  return m;
}

// The library's scenes, made once with one render thread.
const std::vector<Scene>& scenes() {
  static const std::vector<Scene> s = [] {
    std::vector<Scene> v;
    StereoSceneOptions o;
    o.threads = 1;
    for (int i = 0; i < kScenes; ++i)
      v.push_back(make_stereo_scene(objects(), icub(), kSeed, i, {}, o));
    return v;
  }();
  return s;
}

// The gaze puts the object's centre on the principal points (averaged over the two eyes) for a
// spot of the workspace, here the bundled box_front scene's object position.
TEST(EvalStereoGaze, CentresTheObjectLikeTheBundledScenes) {
  const Vec3 target(-0.30, 0.10, -0.1075);
  const std::vector<double> q = gaze_head_joints(icub(), target);
  ASSERT_EQ(q.size(), 9u);
  // data/scenes/box_front/render.yaml, chosen by hand: neck pitch -0.4887, neck yaw -0.2269.
  EXPECT_NEAR(q[3], -0.4887, 0.03);
  EXPECT_NEAR(q[5], -0.2269, 0.03);
  const render::StereoRig rig = render::rig_from_head_joints(icub(), q, "test", "gaze");
  const render::Vec2 l = render::project(rig.left, target), r = render::project(rig.right, target);
  EXPECT_NEAR(0.5 * (l.x() + r.x()), 0.5 * (rig.left.intrinsics.cx + rig.right.intrinsics.cx), 0.5);
  EXPECT_NEAR(0.5 * (l.y() + r.y()), 0.5 * (rig.left.intrinsics.cy + rig.right.intrinsics.cy), 0.5);
}

// Same object and pose as the synthetic scene of the same seed and index; a cloud from the chain
// with points for most scenes, on the true surface; the fields the synth draws set are zero.
TEST(EvalStereoSlow, CloudsFromRenderedPairsOnTheTrueSurface) {
  int with_points = 0, close = 0, enough = 0;
  for (int i = 0; i < kScenes; ++i) {
    const Scene& s = scenes()[std::size_t(i)];
    const Scene synth = make_scene(objects(), kSeed, i);
    EXPECT_TRUE(s.stereo);
    EXPECT_EQ(s.object, synth.object);
    EXPECT_EQ(s.rest, synth.rest);
    EXPECT_EQ(s.truth.translation, synth.truth.translation);
    EXPECT_EQ(s.points, int(s.cloud.size()));
    EXPECT_EQ(s.sigma, 0.0);
    EXPECT_EQ(s.outliers, 0);
    // The viewpoint is the left camera centre, about 0.47 m from the object.
    EXPECT_NEAR((s.viewpoint - s.truth.translation).norm(), 0.47, 0.08) << i;
    std::printf("[ measured ] scene %d %s: %d points, median distance to the surface %.2f mm\n", i,
                objects()[std::size_t(s.object)].name.c_str(), s.points,
                1e3 * s.cloud_median_distance);
    with_points += s.points > 0;
    enough += s.points >= kMinStereoPoints;
    close += s.points > 0 && s.cloud_median_distance < 0.01;
    EXPECT_DOUBLE_EQ(
        s.cloud_median_distance,
        median_surface_distance(objects()[std::size_t(s.object)].shape, s.truth, s.cloud));
  }
  // Seed 2014: 24, 1, 11 and 19 points; medians 0.7, 1.2, 0.8 and 1.4 mm. The glue stick on its
  // cap shows the chain almost nothing it can match (one point): a too-few-points row.
  EXPECT_GE(with_points, 3);
  EXPECT_GE(enough, 3);
  EXPECT_GE(close, 3);
  // Mutation: the truth moved sideways by 6 cm puts the ball's cloud off its surface.
  const Scene& ball = scenes()[2];
  Pose moved = ball.truth;
  moved.translation.y() += 0.06;
  EXPECT_GT(median_surface_distance(objects()[2].shape, moved, ball.cloud), 0.01);
}

// Seed 2014's scene 32 (a box near the table's edge in the image): no table rectangle holds
// its silhouette with the 24-px margin, which `ugrasp render` refuses; the run keeps the scene
// with the silhouette held without the margin (0 points, as with the plain largest rectangle).
TEST(EvalStereoSlow, ObjectAtTheTableEdgeInTheImageKeepsItsScene) {
  constexpr int kEdgeScene = 32;
  const Scene drawn = make_scene(objects(), kSeed, kEdgeScene);
  const EvalObject& obj = objects()[std::size_t(drawn.object)];
  const render::StereoRig rig = render::rig_from_head_joints(
      icub(), gaze_head_joints(icub(), drawn.truth.translation), "test", "gaze");
  io::Scene world;
  const grasp::EnvironmentBox& t = SceneOptions{}.workspace.table;
  world.table = {t.name, t.pose, t.size};
  render::RenderOptions ro;
  ro.threads = 1;
  const render::RenderedView left = render::render_view(
      render::RenderScene(world, obj.shape, obj.texture, drawn.truth), rig.left, ro, 0);
  const auto box = render::object_silhouette_box(left);
  ASSERT_TRUE(box.has_value());
  EXPECT_THROW(render::scene_table_roi(world.table, rig.left, left, "t"), InputError);
  const std::array<int, 4> roi =
      render::table_roi(world.table, rig.left, render::kRoiInset, "t", box, 0);
  EXPECT_LE(roi[0], (*box)[0]);
  EXPECT_GE(roi[0] + roi[2], (*box)[0] + (*box)[2]);
  EXPECT_LE(roi[1], (*box)[1]);
  EXPECT_GE(roi[1] + roi[3], (*box)[1] + (*box)[3]);

  StereoSceneOptions o;
  o.threads = 1;
  Scene s;
  ASSERT_NO_THROW(s = make_stereo_scene(objects(), icub(), kSeed, kEdgeScene, {}, o));
  EXPECT_TRUE(s.stereo);
  EXPECT_EQ(s.object, drawn.object);
  EXPECT_EQ(s.points, 0);  // a too-few-points row
  std::printf("[ measured ] scene %d %s: %d points, median distance to the surface %.2f mm\n",
              kEdgeScene, obj.name.c_str(), s.points, 1e3 * s.cloud_median_distance);
}

std::string without_timings(const std::string& csv, int columns) {
  std::istringstream in(csv);
  std::string line, out;
  while (std::getline(in, line)) {
    for (int k = 0; k < columns; ++k) line.erase(line.rfind(','));
    out += line + "\n";
  }
  return out;
}

// The CLI: unsharded with 2 threads, shards 1/2 and 2/2 with 1 thread, merged; the rows are the
// library's scenes (made with 1 render thread), too-few-point rows counted apart.
TEST(EvalStereoSlow, ShardsMergeToTheUnshardedRunAnyThreads) {
  const std::string dir = test::test_dir("ugrasp_eval") + "/stereo";
  const std::string common = " --quiet --stereo --scenes 4 --seed 2014 --representatives 10";
  ASSERT_EQ(run_cli("eval" + common + " --threads 2 -o " + dir + "/full").code, 0);
  ASSERT_EQ(run_cli("eval" + common + " --threads 1 --shard 1/2 -o " + dir + "/s1").code, 0);
  ASSERT_EQ(run_cli("eval" + common + " --threads 1 --shard 2/2 -o " + dir + "/s2").code, 0);
  ASSERT_EQ(run_cli("eval --merge " + dir + "/s2 " + dir + "/s1 -o " + dir + "/merged").code, 0);
  const std::string agg = read_text(dir + "/full/aggregate.json");
  EXPECT_EQ(agg, read_text(dir + "/merged/aggregate.json"));
  // 7 timing columns in a stereo run: the six of a synthetic one and cloud_s.
  EXPECT_EQ(without_timings(read_text(dir + "/full/rows.csv"), 7),
            without_timings(read_text(dir + "/merged/rows.csv"), 7));
  EXPECT_NE(agg, read_text(dir + "/s1/aggregate.json"));

  const auto rows = nlohmann::json::parse(read_text(dir + "/merged/rows.json"))["rows"];
  ASSERT_EQ(rows.size(), std::size_t(kScenes));
  int too_few = 0;
  for (int i = 0; i < kScenes; ++i) {
    const Scene& s = scenes()[std::size_t(i)];
    EXPECT_EQ(rows[i]["points"], s.points) << i;
    EXPECT_EQ(double(rows[i]["cloud_median_distance"]), s.cloud_median_distance) << i;
    const bool few = s.points < kMinStereoPoints;
    EXPECT_EQ(bool(rows[i]["too_few_points"]), few) << i;
    too_few += few;
    if (few) {
      EXPECT_FALSE(bool(rows[i]["methods"]["robust"]["has_grasp"]));
      EXPECT_EQ(int(rows[i]["particles"]), 0);
    } else {
      EXPECT_GT(int(rows[i]["particles"]), 0);
    }
  }
  const auto j = nlohmann::json::parse(agg);
  EXPECT_EQ(j["parameters"]["stereo"], true);
  EXPECT_EQ(int(j["all"]["too_few_points"]), too_few);
  EXPECT_EQ(int(j["all"]["scenes"]), kScenes - too_few);
  const std::string md = read_text(dir + "/merged/results.md");
  EXPECT_NE(md.find("--stereo"), std::string::npos);
  EXPECT_NE(md.find("too few points"), std::string::npos);

  // A stereo shard does not merge with a synthetic one: its parameters say stereo.
  const std::string other = dir + "/synthetic";
  std::filesystem::create_directories(other);
  std::string text = read_text(dir + "/s2/rows.json");
  const auto at = text.find("\"stereo\": true");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 14, "\"stereo\": false");
  test::write_text(other + "/rows.json", text);
  const auto res = run_cli("eval --merge " + dir + "/s1 " + other + " -o " + dir + "/bad");
  EXPECT_EQ(res.code, 2);
  EXPECT_NE(res.err.find("parameters"), std::string::npos) << res.err;
  // --stereo is a run option: not with --merge.
  const auto res2 = run_cli("eval --merge " + dir + "/s1 --stereo -o " + dir + "/bad");
  EXPECT_EQ(res2.code, 2);
  EXPECT_NE(res2.err.find("--stereo"), std::string::npos) << res2.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad"));
}

}  // namespace
}  // namespace ugrasp::eval::stereo_test
