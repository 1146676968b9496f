// The stereo-pair renderer (include/ugrasp/render/): its projection against OpenCV's
// projectPoints with the iCub's distortion, the object's silhouette against the projected shape,
// determinism of the noise, the calibration it describes, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "ugrasp/core/error.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/io/object_file.hpp"
#include "ugrasp/io/scene_file.hpp"
#include "ugrasp/render/camera.hpp"
#include "ugrasp/render/renderer.hpp"
#include "ugrasp/render/scene_render.hpp"
#include "ugrasp/robot/model.hpp"
#include "ugrasp/vision/calibration.hpp"

namespace ugrasp::render {
namespace {

const std::string kData = UGRASP_DATA_DIR;
// The box-front view: eyes looking down at (-0.30, 0.10, -0.11) (data/scenes/box_front).
const std::vector<double> kHead = {0, 0, 0, -0.4887, 0, -0.2269, -0.61, 0, 0.1396};

const robot::RobotModel& icub() {
  static const robot::RobotModel m = robot::load_robot_model(kData + "/robots/icub.yaml");
  return m;
}

io::Scene table_scene(const std::string& extra = "") {
  return io::parse_scene(
      "format: ugrasp.scene/1\nrobot: ../robots/icub.yaml\narm: right\n"
      "table: {position: [-0.45, 0.0, -0.165], size: [0.6, 1.2, 0.03]}\n" +
          extra,
      kData + "/scenes/test_render.yaml");
}

// Pixels on a grid over the whole image, corners included.
std::vector<Vec2> grid_pixels(const robot::CameraIntrinsics& k) {
  std::vector<Vec2> px;
  for (int y = 0; y <= 12; ++y)
    for (int x = 0; x <= 16; ++x)
      px.emplace_back(x * (k.width - 1) / 16.0, y * (k.height - 1) / 12.0);
  return px;
}

TEST(RenderCamera, PixelRaysReprojectToTheirPixelsThroughOpenCv) {
  const StereoRig rig = rig_from_head_joints(icub(), kHead, "test", "head");
  for (const CameraView* c : {&rig.left, &rig.right}) {
    const std::vector<Vec2> px = grid_pixels(c->intrinsics);
    std::vector<Vec3> world;
    for (std::size_t i = 0; i < px.size(); ++i)
      world.push_back(c->pose * (pixel_ray(c->intrinsics, px[i]) * (0.2 + 0.01 * i)));
    const std::vector<Vec2> cv = project_points_opencv(*c, world);
    double worst = 0;
    for (std::size_t i = 0; i < px.size(); ++i) {
      worst = std::max(worst, (cv[i] - px[i]).norm());
      EXPECT_LT((project(*c, world[i]) - cv[i]).norm(), 1e-9);  // our model is OpenCV's
    }
    EXPECT_LT(worst, 1e-6) << "pixel -> ray -> cv::projectPoints";

    // Mutation: rays of the undistorted pinhole (distortion ignored) miss by pixels.
    robot::CameraIntrinsics pinhole = c->intrinsics;
    pinhole.distortion.clear();
    std::vector<Vec3> wrong;
    for (const Vec2& p : px) wrong.push_back(c->pose * pixel_ray(pinhole, p));
    const std::vector<Vec2> cv_wrong = project_points_opencv(*c, wrong);
    double worst_wrong = 0;
    for (std::size_t i = 0; i < px.size(); ++i)
      worst_wrong = std::max(worst_wrong, (cv_wrong[i] - px[i]).norm());
    EXPECT_GT(worst_wrong, 20.0);
  }
}

// A tiny white sphere on black, rendered with 8 x 8 samples: the centroid of its brightness is
// where cv::projectPoints puts its centre, to 0.1 px, near the centre and near the corners.
TEST(RenderCamera, TinySphereLandsWhereOpenCvProjectsItsCentre) {
  const StereoRig rig = rig_from_head_joints(icub(), kHead, "test", "head");
  io::TextureHints white;
  white.color = Vec3::Ones();
  SceneColours colours;
  colours.background = Vec3::Zero();
  colours.table = Vec3::Zero();
  colours.table_noise = 0;
  RenderOptions o;
  o.supersampling = 8;
  o.noise_sigma = 0;
  o.ambient = 1.0;
  o.diffuse = 0.0;
  o.shadows = false;
  const io::Scene scene = table_scene();
  int cases = 0;
  for (const CameraView* c : {&rig.left, &rig.right})
    for (const Vec2& target : {Vec2(320, 240), Vec2(40, 40), Vec2(600, 440), Vec2(60, 420)}) {
      const Vec3 centre = c->pose * (pixel_ray(c->intrinsics, target) * 0.4);
      const Vec2 expected = project_points_opencv(*c, {centre})[0];
      for (const double shift : {0.0, 0.0005}) {
        const RenderScene s(scene, Sphere(0.002), white,
                            Pose(Quat::Identity(), centre + Vec3(0, shift, 0)), colours);
        // Render only a 24 x 24 window around the target: a camera whose image is that window.
        CameraView win = *c;
        const int x0 = static_cast<int>(target.x()) - 12, y0 = static_cast<int>(target.y()) - 12;
        win.intrinsics.cx -= x0, win.intrinsics.cy -= y0;
        win.intrinsics.width = win.intrinsics.height = 24;
        const RenderedView v = render_view(s, win, o, 0);
        double sum = 0, sx = 0, sy = 0;
        for (int y = 0; y < 24; ++y)
          for (int x = 0; x < 24; ++x) {
            const double g = v.image.rgb[3 * (static_cast<std::size_t>(y) * 24 + x)];
            sum += g, sx += g * (x + x0), sy += g * (y + y0);
          }
        ASSERT_GT(sum, 0);
        const double err = (Vec2(sx / sum, sy / sum) - expected).norm();
        if (shift == 0)
          EXPECT_LT(err, 0.1) << "target " << target.transpose();
        else
          EXPECT_GT(err, 0.2) << "a 0.5 mm shift must show";  // the check can fail
        ++cases;
      }
    }
  EXPECT_EQ(cases, 16);
}

// Pixels where the rendered object labels and the pixels that dense surface samples of the shape
// project to (cv::projectPoints) disagree by more than one pixel: a labelled pixel with no
// projected pixel among its 3 x 3 neighbours, or the converse. (Exactly on the outline the two
// differ by rounding: a sample inside the silhouette may round to a pixel whose centre is out.)
int silhouette_mismatch(const AnyShape& shape, const Pose& truth, const Pose& drawn,
                        const CameraView& cam) {
  const io::Scene scene = table_scene();
  const RenderScene s(scene, shape, default_texture(), drawn);
  RenderOptions o;
  o.supersampling = 1;
  o.noise_sigma = 0;
  o.shadows = false;
  const RenderedView v = render_view(s, cam, o, 0);
  const int w = cam.intrinsics.width, h = cam.intrinsics.height;
  std::vector<char> proj(static_cast<std::size_t>(w) * h, 0), label(proj.size(), 0);
  for (std::size_t i = 0; i < label.size(); ++i) label[i] = v.labels[i] == kObject;
  Rng rng(7);
  std::vector<Vec3> pts;
  for (int i = 0; i < 200000; ++i)
    pts.push_back(truth *
                  std::visit([&](const auto& x) { return x.sample_surface(rng).point; }, shape));
  for (const Vec2& p : project_points_opencv(cam, pts)) {
    const long x = std::lround(p.x()), y = std::lround(p.y());
    if (x >= 0 && y >= 0 && x < w && y < h) proj[static_cast<std::size_t>(y * w + x)] = 1;
  }
  auto near = [&](const std::vector<char>& m, int x, int y) {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if (xx >= 0 && yy >= 0 && xx < w && yy < h && m[static_cast<std::size_t>(yy * w + xx)])
          return true;
      }
    return false;
  };
  int bad = 0, area = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y * w + x);
      area += label[i];
      if ((label[i] && !near(proj, x, y)) || (proj[i] && !near(label, x, y))) ++bad;
    }
  EXPECT_GT(area, 500);
  return bad;
}

TEST(RenderImage, SilhouetteMatchesTheProjectedShape) {
  const StereoRig rig = rig_from_head_joints(icub(), kHead, "test", "head");
  const Pose box_pose(Quat(Eigen::AngleAxisd(0.5 * kPi, Vec3::UnitZ())),
                      Vec3(-0.30, 0.10, -0.1075));
  const Pose cyl_pose(Quat::Identity(), Vec3(-0.30, 0.10, -0.10));
  const Pose ball_pose(Quat::Identity(), Vec3(-0.30, 0.10, -0.13));
  struct Case {
    AnyShape shape;
    Pose pose;
  };
  const std::vector<Case> cases = {
      {Box(0.055, 0.035, 0.085), box_pose},
      {Cylinder(0.014, 0.1), cyl_pose},
      {Sphere(0.02), ball_pose},
      {io::load_object_file(kData + "/objects/horse.yaml").shape, cyl_pose}};
  for (const Case& c : cases)
    for (const CameraView* cam : {&rig.left, &rig.right}) {
      EXPECT_EQ(silhouette_mismatch(c.shape, c.pose, c.pose, *cam), 0) << describe(c.shape);
      Pose shifted = c.pose;
      shifted.translation.y() += 0.004;  // 4 mm sideways: ~4 px at 0.48 m
      EXPECT_GT(silhouette_mismatch(c.shape, c.pose, shifted, *cam), 100) << describe(c.shape);
    }
}

// A quarter-size camera keeps the determinism tests quick.
CameraView small_camera(const CameraView& c) {
  CameraView s = c;
  s.intrinsics.width = 160, s.intrinsics.height = 120;
  s.intrinsics.fx *= 0.25, s.intrinsics.fy *= 0.25, s.intrinsics.cx *= 0.25,
      s.intrinsics.cy *= 0.25;
  return s;
}

TEST(RenderImage, SameSeedSameBytesAnyThreadsOtherSeedOtherNoise) {
  const StereoRig rig = rig_from_head_joints(icub(), kHead, "test", "head");
  const io::ObjectModel box = io::load_object_file(kData + "/objects/box.yaml");
  const RenderScene s(table_scene(), box.shape, box.texture,
                      Pose(Quat::Identity(), Vec3(-0.30, 0.10, -0.1075)));
  const CameraView cam = small_camera(rig.left);
  RenderOptions o;
  o.threads = 1;
  const RenderedView a = render_view(s, cam, o, 0);
  o.threads = 3;
  const RenderedView b = render_view(s, cam, o, 0);
  EXPECT_EQ(a.image.rgb, b.image.rgb);
  EXPECT_EQ(a.labels, b.labels);
  o.seed = 2;
  const RenderedView c = render_view(s, cam, o, 0);
  ASSERT_EQ(a.image.rgb.size(), c.image.rgb.size());
  // The two differ by the difference of two independent noises: sigma * sqrt(2) (clipping aside).
  double sum2 = 0;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.image.rgb.size(); ++i) {
    const double d = double(a.image.rgb[i]) - c.image.rgb[i];
    sum2 += d * d, differ += d != 0;
  }
  const double rms = std::sqrt(sum2 / a.image.rgb.size());
  EXPECT_NEAR(rms, 2.0 * std::sqrt(2.0), 0.3);
  EXPECT_GT(differ, a.image.rgb.size() / 2);
  // The right camera's noise streams differ from the left's.
  const RenderedView r = render_view(s, cam, o, 1);
  EXPECT_NE(r.image.rgb, c.image.rgb);
  // Without noise the seed does not matter.
  o.noise_sigma = 0;
  const RenderedView n1 = render_view(s, cam, o, 0);
  o.seed = 99;
  EXPECT_EQ(render_view(s, cam, o, 0).image.rgb, n1.image.rgb);
}

TEST(RenderCamera, CalibrationDescribesTheEyePoses) {
  const StereoRig rig = rig_from_head_joints(icub(), kHead, "test", "head");
  const vision::StereoCalibration c = calibration_of(rig);
  EXPECT_NEAR(c.baseline(), 0.068, 1e-9);  // iCub eyes 2 x 34 mm apart
  // X_right = R X_left + T for a world point.
  const Vec3 p(-0.3, 0.1, -0.1);
  const Vec3 xl = rig.left.pose.inverse_apply(p), xr = rig.right.pose.inverse_apply(p);
  EXPECT_LT((c.R * xl + c.T - xr).norm(), 1e-12);
  EXPECT_EQ(c.M1(0, 0), icub().camera("left").intrinsics.fx);
  EXPECT_EQ(c.M2(1, 2), icub().camera("right").intrinsics.cy);
  EXPECT_EQ(c.D1[0], icub().camera("left").intrinsics.distortion[0]);
  EXPECT_EQ(c.image_width, 640);
  // The file round-trips.
  const vision::StereoCalibration back = vision::parse_stereo_calibration(
      vision::format_stereo_calibration(c, vision::CalibrationFormat::kYaml), "mem");
  EXPECT_EQ(back.T, c.T);
  // A left pose with the zero-joint extrinsics keeps the baseline.
  const StereoRig lp = rig_from_left_pose(icub(), rig.left.pose);
  EXPECT_NEAR(calibration_of(lp).baseline(), 0.068, 1e-9);
  EXPECT_EQ(lp.left.pose.translation, rig.left.pose.translation);
}

TEST(RenderImage, TableRoiIsInsetInsideTheTable) {
  const StereoRig rig = rig_from_head_joints(icub(), kHead, "test", "head");
  const io::Scene scene = table_scene();
  const std::array<int, 4> roi = table_roi(scene.table, rig.left, kRoiInset, "t");
  const RenderScene s(scene, Sphere(0.001), default_texture(),
                      Pose(Quat::Identity(), Vec3(5, 5, 5)));
  RenderOptions o;
  o.supersampling = 1, o.noise_sigma = 0, o.shadows = false;
  const RenderedView v = render_view(s, rig.left, o, 0);
  // Every pixel of the rectangle is table; outside it lie both background (beyond the table's
  // edges) and table (the inset ring at least), so GrabCut sees the table as background.
  std::size_t outside_bg = 0, outside_table = 0, inside = 0, inside_table = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const bool in = x >= roi[0] && x < roi[0] + roi[2] && y >= roi[1] && y < roi[1] + roi[3];
      const std::uint8_t l = v.labels[static_cast<std::size_t>(y * 640 + x)];
      if (in) ++inside, inside_table += l == kTable;
      if (!in && l == kBackground) ++outside_bg;
      if (!in && l == kTable) ++outside_table;
    }
  EXPECT_EQ(inside_table, inside);
  EXPECT_GT(inside, 640u * 480u / 4);  // the rectangle is most of the table's image
  EXPECT_GT(outside_bg, 1000u);
  EXPECT_GE(outside_table, 2u * kRoiInset * std::size_t(roi[2] + roi[3]));
  EXPECT_GE(roi[0], kRoiInset);
  EXPECT_LE(roi[0] + roi[2], 640 - kRoiInset);
  EXPECT_THROW(table_roi(scene.table, rig.left, 400, "t"), InputError);

  // With an object box the rectangle holds it grown by the margin: a box in the middle keeps the
  // largest rectangle; one low in it (like box_placement_8's) gives a rectangle reaching below
  // it, still all table; a box no table rectangle holds is an error naming the margin.
  const int cx = roi[0] + roi[2] / 2, cy = roi[1] + roi[3] / 2;
  EXPECT_EQ(table_roi(scene.table, rig.left, kRoiInset, "t", std::array<int, 4>{cx, cy, 10, 10},
                      kRoiObjectMargin),
            roi);
  const std::array<int, 4> low{cx, roi[1] + roi[3] - 20, 30, 20};
  const std::array<int, 4> held =
      table_roi(scene.table, rig.left, kRoiInset, "t", low, kRoiObjectMargin);
  EXPECT_LE(held[0], low[0] - kRoiObjectMargin);
  EXPECT_LE(held[1], low[1] - kRoiObjectMargin);
  EXPECT_GE(held[0] + held[2], low[0] + low[2] + kRoiObjectMargin);
  EXPECT_GE(held[1] + held[3], low[1] + low[3] + kRoiObjectMargin);
  for (int y = held[1]; y < held[1] + held[3]; ++y)
    for (int x = held[0]; x < held[0] + held[2]; ++x)
      ASSERT_EQ(v.labels[static_cast<std::size_t>(y * 640 + x)], kTable) << x << ", " << y;
  try {
    table_roi(scene.table, rig.left, kRoiInset, "t", std::array<int, 4>{0, 0, 640, 480},
              kRoiObjectMargin);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("24-pixel margin"), std::string::npos) << e.what();
  }
}

// Bad input: an InputError naming the file and field, and nothing written.
TEST(RenderFiles, BadInputWritesNothing) {
  namespace fs = std::filesystem;
  const std::string dir = testing::TempDir() + "ugrasp_render_bad";
  fs::remove_all(dir);
  const std::string scene_file = kData + "/scenes/box_front/render.yaml";
  const std::string text = [&] {
    std::ifstream in(scene_file);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  struct Case {
    std::string from, to, message;
  };
  const std::vector<Case> cases = {
      {"truth: {", "# truth: {", "'truth' is missing"},
      {"object: ../../objects/box.yaml", "", "'object' is missing"},
      {"camera: {head_joints: [0, 0, 0, ", "camera: {head_joints: [0, 0, ",
       "'camera.head_joints' has 8 values"},
      {"-0.61, 0,", "-0.9, 0,", "'camera.head_joints[6]' (eyes_tilt"},
      {"camera: {", "# camera: {", "'camera' is missing"},
  };
  for (const Case& c : cases) {
    std::string t = text;
    const std::size_t at = t.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    t.replace(at, c.from.size(), c.to);
    const std::string bad = kData + "/scenes/box_front/bad_render_test.yaml";
    { std::ofstream(bad) << t; }
    try {
      render_scene_files(bad, dir);
      ADD_FAILURE() << "accepted: " << c.message;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bad_render_test.yaml"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
    fs::remove(bad);
    EXPECT_FALSE(fs::exists(dir)) << c.message;
  }
}

}  // namespace
}  // namespace ugrasp::render
