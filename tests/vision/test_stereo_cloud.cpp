// The stereo chain on every rendered scene shipped in data/scenes/ (a scene.yaml with a recorded
// pair and a truth pose): >= 8 points, median distance to the true object surface <= 5 mm, 95th
// percentile <= 2 cm; the left segmentation mask covers >= 80 % of the object's true silhouette
// (from the renderer's ray caster) and <= 5 % of the table. A truth moved by 2 cm must break the
// distance check (the check can fail), and the camera pose must come from the eye chain.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <variant>
#include <vector>

#include "ugrasp/core/error.hpp"
#include "ugrasp/io/object_file.hpp"
#include "ugrasp/io/scene_file.hpp"
#include "ugrasp/io/shape_spec.hpp"
#include "ugrasp/render/camera.hpp"
#include "ugrasp/render/renderer.hpp"
#include "ugrasp/robot/model.hpp"
#include "ugrasp/vision/stereo_cloud.hpp"
#include "vision/vision_test_util.hpp"

namespace ugrasp::vision {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> rendered_scenes() {
  std::vector<std::string> out;
  const fs::path dir = fs::path(UGRASP_DATA_DIR) / "scenes";
  for (const auto& e : fs::directory_iterator(dir)) {
    const fs::path s = e.path() / "scene.yaml";
    if (!e.is_directory() || !fs::exists(s)) continue;
    const io::Scene scene = io::load_scene_file(s.string());
    if (scene.camera && !scene.camera->left_image.empty() && scene.truth && !scene.object.empty())
      out.push_back(s.string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

std::vector<double> surface_distances(const AnyShape& shape, const Pose& truth,
                                      const std::vector<Vec3>& points) {
  std::vector<double> d;
  for (const Vec3& p : points) {
    const Vec3 q = truth.inverse_apply(p);
    const Vec3 c = std::visit([&](const auto& x) { return x.closest(q).point; }, shape);
    d.push_back((c - q).norm());
  }
  return d;
}

struct Silhouette {
  std::vector<std::uint8_t> labels;  // render::Label per left pixel
};

Silhouette left_labels(const io::Scene& scene, const AnyShape& shape) {
  const robot::RobotModel model = robot::load_robot_model(scene.robot);
  io::TextureHints texture = render::default_texture();
  if (io::is_object_file_spec(scene.object)) texture = io::load_object_file(scene.object).texture;
  const render::RenderScene rs(scene, shape, texture, *scene.truth);
  const robot::CameraIntrinsics& k = model.camera(render::kLeftCamera).intrinsics;
  const Pose cam = left_camera_pose(scene, model);
  Silhouette s;
  s.labels.resize(static_cast<std::size_t>(k.width * k.height));
  for (int y = 0; y < k.height; ++y)
    for (int x = 0; x < k.width; ++x) {
      const Vec3 dir = cam.rotation * render::pixel_ray(k, Vec2(x, y));
      s.labels[static_cast<std::size_t>(y * k.width + x)] = rs.cast(cam.translation, dir).first;
    }
  return s;
}

// The targets on every shipped rendered scene: >= 8 points, median distance to the true surface
// <= 5 mm, 95th percentile <= 2 cm, mask >= 80 % of the object's silhouette and <= 5 % of the
// table. Measured (docs/vision.md): all 12 scenes meet all four. Without the neighbour support
// test the 95th percentile is met on fewer; without the scale test ball_front keeps a point on
// its rim 47 mm off. The test holds those counts, so a regression on any scene fails it.
TEST(RenderedScenes, CloudsLieOnTheTrueSurfaceAndMasksCoverTheObject) {
  const std::vector<std::string> scenes = rendered_scenes();
  ASSERT_GE(scenes.size(), 12u);
  int enough_points = 0, median_ok = 0, p95_ok = 0, masks_ok = 0, p95_ok_unsupported = 0;
  int scenes_checked_without_scale_test = 0, scenes_checked_with_chance_test = 0;
  for (const std::string& path : scenes) {
    SCOPED_TRACE(path);
    const io::Scene scene = io::load_scene_file(path);
    const AnyShape shape = io::load_shape(scene.object);
    const StereoCloudResult r = stereo_cloud(scene);
    const std::vector<double> d = surface_distances(shape, *scene.truth, r.cloud.points);
    const double median = d.empty() ? INFINITY : quantile(d, 0.5);
    const double p95 = d.empty() ? INFINITY : quantile(d, 0.95);
    const Silhouette sil = left_labels(scene, shape);
    const GrayImage& mask = r.left_segmentation->mask;
    std::size_t object = 0, object_hit = 0, table = 0, table_hit = 0;
    for (std::size_t i = 0; i < sil.labels.size(); ++i) {
      const bool m = mask.pixels[i] != 0;
      if (sil.labels[i] == render::kObject) {
        ++object;
        object_hit += m;
      } else if (sil.labels[i] == render::kTable) {
        ++table;
        table_hit += m;
      }
    }
    const double coverage = static_cast<double>(object_hit) / static_cast<double>(object);
    const double on_table = static_cast<double>(table_hit) / static_cast<double>(table);
    std::printf(
        "%s: features %zu/%zu, matches %zu, points %zu, median %.2f mm, p95 %.2f mm, max %.2f "
        "mm; mask covers %.1f %% of %zu object px, %.2f %% of the table; %.3f s (seg %.3f, "
        "feat %.3f, match %.3f, tri %.3f)\n",
        path.c_str(), r.counts.features_left, r.counts.features_right, r.counts.matches,
        r.counts.points, 1e3 * median, 1e3 * p95, d.empty() ? INFINITY : 1e3 * quantile(d, 1.0),
        100 * coverage, object, 100 * on_table, r.timings.total, r.timings.segmentation,
        r.timings.features, r.timings.matching, r.timings.triangulation);
    masks_ok += coverage >= 0.8 && on_table <= 0.05;
    EXPECT_LE(on_table, 0.05);  // never the table: the rectangle lies on it
    // The counts account for every left feature with a candidate and every match (the
    // ledger docs/vision.md describes under `ugrasp cloud`).
    const StereoCloudCounts& n = r.counts;
    EXPECT_EQ(n.left_with_candidates,
              n.rejected_ratio + n.rejected_chance + n.rejected_left_right + n.matches);
    EXPECT_EQ(n.matches,
              n.rejected_depth + n.rejected_reprojection + n.rejected_support + n.points);
    EXPECT_LE(n.rejected_scale, n.rejected_scale_pairs);
    EXPECT_LE(n.rejected_scale + n.left_with_candidates, n.features_left);
    if (r.counts.points < 8) continue;
    ++enough_points;
    median_ok += median <= 0.005;
    p95_ok += p95 <= 0.02;
    // Mutation: without the neighbour support test the wrong matches stay.
    StereoCloudOptions no_support;
    no_support.max_surface_slant = 0;
    const StereoCloudResult u = stereo_cloud(scene, no_support);
    EXPECT_EQ(u.counts.rejected_support, 0u);
    EXPECT_EQ(u.counts.points, r.counts.points + r.counts.rejected_support);
    p95_ok_unsupported +=
        quantile(surface_distances(shape, *scene.truth, u.cloud.points), 0.95) <= 0.02;
    // Mutations. Without the scale test ball_front keeps a feature on its rim matched to one of
    // another scale (47 mm off the sphere). The optional a-contrario test removes what is left
    // beyond 1 cm on box_placement_3.
    const std::string name = fs::path(path).parent_path().filename().string();
    if (name == "ball_front") {
      StereoCloudOptions no_scale_test;
      no_scale_test.matching.max_scale_ratio = 0;
      const StereoCloudResult w = stereo_cloud(scene, no_scale_test);
      EXPECT_GT(quantile(surface_distances(shape, *scene.truth, w.cloud.points), 1.0), 0.02);
      ++scenes_checked_without_scale_test;
    }
    if (name == "box_placement_3") {
      StereoCloudOptions chance_test;
      chance_test.matching.chance_quantile = 0.05;
      const StereoCloudResult w = stereo_cloud(scene, chance_test);
      EXPECT_GT(quantile(d, 1.0), 0.01);
      EXPECT_LT(quantile(surface_distances(shape, *scene.truth, w.cloud.points), 1.0), 0.01);
      ++scenes_checked_with_chance_test;
    }
    // box_front (paper Sec. 5.3.1): most points lie on the printed face towards the robot (the
    // box's +-y face, the one nearer the camera), though every face is printed.
    if (name == "box_front") {
      std::size_t on_front = 0;
      const Vec3 eye = scene.truth->inverse_apply(r.left_camera.translation);
      for (const Vec3& p : r.cloud.points) {
        const Vec3 q = scene.truth->inverse_apply(p);
        on_front += std::abs(std::abs(q.y()) - 0.0175) < 0.003 && q.y() * eye.y() > 0;
      }
      std::printf("box_front: %zu of %zu points on the front face\n", on_front,
                  r.cloud.points.size());
      EXPECT_GT(2 * on_front, r.cloud.points.size());
    }
    // The viewpoint is the left camera centre; the points are in front of it.
    ASSERT_TRUE(r.cloud.viewpoint);
    EXPECT_EQ(r.cloud.viewpoint->translation, r.left_camera.translation);
    for (std::size_t k = 0; k < r.camera_points.size(); ++k)
      EXPECT_LT((r.left_camera * r.camera_points[k] - r.cloud.points[k]).norm(), 1e-12);

    // Mutation: the truth moved by 2 cm along the viewing direction breaks the median check.
    Pose moved = *scene.truth;
    moved.translation += 0.02 * (r.left_camera.rotation * Vec3::UnitZ());
    EXPECT_GT(quantile(surface_distances(shape, moved, r.cloud.points), 0.5), 0.005);
  }
  std::printf(
      "[ measured ] of %zu scenes: masks %d, >= 8 points %d, median <= 5 mm %d, p95 <= 2 cm %d "
      "(without the support test %d)\n",
      scenes.size(), masks_ok, enough_points, median_ok, p95_ok, p95_ok_unsupported);
  EXPECT_EQ(masks_ok, 12);
  EXPECT_EQ(enough_points, 12);
  EXPECT_EQ(median_ok, enough_points);
  EXPECT_EQ(p95_ok, enough_points);
  EXPECT_GT(p95_ok, p95_ok_unsupported);
  EXPECT_EQ(scenes_checked_without_scale_test, 1);
  EXPECT_EQ(scenes_checked_with_chance_test, 1);
}

TEST(RenderedScenes, WithoutSegmentationTheWholeImageIsMatched) {
  const std::vector<std::string> scenes = rendered_scenes();
  if (scenes.empty()) GTEST_SKIP() << "no rendered scene in data/scenes";
  const io::Scene scene = io::load_scene_file(scenes.front());
  StereoCloudOptions o;
  o.segmentation = false;
  const StereoCloudResult whole = stereo_cloud(scene, o);
  const StereoCloudResult seg = stereo_cloud(scene);
  EXPECT_FALSE(whole.left_segmentation);
  EXPECT_EQ(whole.timings.segmentation, 0.0);
  EXPECT_GE(whole.counts.features_left, seg.counts.features_left);
  std::printf("%s without segmentation: features %zu/%zu, matches %zu, points %zu, %.3f s\n",
              scenes.front().c_str(), whole.counts.features_left, whole.counts.features_right,
              whole.counts.matches, whole.counts.points, whole.timings.total);
}

// The neighbour support test on points made here: a plane slanted by 70 deg (within the 75 deg
// limit) keeps every point, a point 15 cm behind its neighbours is dropped, and only it (on a
// plane that steep, 5 cm at 7 mm across the line of sight is still surface).
TEST(StereoCloud, SupportTestDropsThePointOffItsNeighboursDepth) {
  const StereoCalibration c = test::parallel_pair();
  const double slant = 70 * std::numbers::pi / 180;
  const Vec3 along(std::cos(slant), 0, std::sin(slant));  // depth grows tan(70 deg) per lateral
  Triangulation plane;
  for (int u = -2; u <= 2; ++u)
    for (int v = -2; v <= 2; ++v) {
      plane.points.push_back(Vec3(0, 0, 0.47) + 0.02 * u * along + 0.02 * v * Vec3::UnitY());
      plane.index.push_back(plane.points.size() - 1);
      plane.reprojection_error.push_back(0.1);
    }
  Triangulation t = plane;
  EXPECT_EQ(drop_unsupported_points(t, c, 75, 4), 0u);
  EXPECT_EQ(t.points.size(), 25u);
  const std::size_t centre = 12;
  Triangulation bad = plane;
  bad.points[centre] *= (0.47 + 0.15) / 0.47;  // same pixel, 15 cm deeper
  t = bad;
  EXPECT_EQ(drop_unsupported_points(t, c, 75, 4), 1u);
  ASSERT_EQ(t.points.size(), 24u);
  EXPECT_EQ(std::find(t.index.begin(), t.index.end(), centre), t.index.end());
  // Mutations: off keeps it; a twin keypoint at the same pixel is no support.
  t = bad;
  EXPECT_EQ(drop_unsupported_points(t, c, 0, 4), 0u);
  t = bad;
  t.points.push_back(bad.points[centre]);  // a second keypoint (another orientation)
  t.index.push_back(100);
  t.reprojection_error.push_back(0.1);
  EXPECT_EQ(drop_unsupported_points(t, c, 75, 4), 2u);
  EXPECT_THROW(drop_unsupported_points(t, c, 90, 4), InputError);
  EXPECT_THROW(drop_unsupported_points(t, c, 75, 0), InputError);
}

TEST(StereoCloud, LeftCameraPoseIsTheLeftEyeChainTip) {
  const std::vector<std::string> scenes = rendered_scenes();
  if (scenes.empty()) GTEST_SKIP() << "no rendered scene in data/scenes";
  io::Scene scene = io::load_scene_file(scenes.front());
  ASSERT_FALSE(scene.camera->head_joints.empty());
  const robot::RobotModel model = robot::load_robot_model(scene.robot);
  robot::JointVector q(9);
  for (int i = 0; i < 9; ++i) q(i) = scene.camera->head_joints[static_cast<std::size_t>(i)];
  const Pose tip = model.chain("left_eye").tip_pose(q);
  const Pose got = left_camera_pose(scene, model);
  EXPECT_LT((got.translation - tip.translation).norm(), 1e-12);
  EXPECT_LT(rotation_angle(got.rotation, tip.rotation), 1e-9);
  // The right eye's tip is a different pose (the check tells the chains apart).
  EXPECT_GT((model.chain("right_eye").tip_pose(q).translation - tip.translation).norm(), 0.05);
  // A given left_pose wins; a wrong joint count is an error naming the field.
  scene.camera->head_joints.pop_back();
  EXPECT_THROW(left_camera_pose(scene, model), InputError);
  try {
    left_camera_pose(scene, model);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camera.head_joints"), std::string::npos);
  }
  scene.camera->left_pose = Pose(Quat::Identity(), Vec3(1, 2, 3));
  EXPECT_EQ(left_camera_pose(scene, model).translation, Vec3(1, 2, 3));
}

}  // namespace
}  // namespace ugrasp::vision
