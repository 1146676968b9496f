// Stereo evaluation scenes (include/ugrasp/eval/stereo_scene.hpp).
#include "ugrasp/eval/stereo_scene.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "ugrasp/core/error.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/render/camera.hpp"
#include "ugrasp/render/renderer.hpp"
#include "ugrasp/vision/stereo_cloud.hpp"

namespace ugrasp::eval {
namespace {

using render::Vec2;

// Head joint indices of the eye chains (robot-joint order, data/robots/icub.yaml).
constexpr int kNeckPitch = 3, kNeckYaw = 5, kEyesTilt = 6, kVergence = 8, kHeadJoints = 9;

// The target's pixel offset from the principal point, averaged over both cameras.
Vec2 gaze_residual(const render::StereoRig& rig, const Vec3& target) {
  const render::Vec2 l = render::project(rig.left, target), r = render::project(rig.right, target);
  return 0.5 * (l - Vec2(rig.left.intrinsics.cx, rig.left.intrinsics.cy)) +
         0.5 * (r - Vec2(rig.right.intrinsics.cx, rig.right.intrinsics.cy));
}

vision::ColorImage to_color(render::RgbImage&& image) {
  vision::ColorImage c;
  c.width = image.width;
  c.height = image.height;
  c.pixels = std::move(image.rgb);  // both interleaved R, G, B, rows top to bottom
  return c;
}

}  // namespace

std::vector<double> gaze_head_joints(const robot::RobotModel& robot, const Vec3& target,
                                     const StereoSceneOptions& options) {
  const robot::KinematicChain& chain = robot.chain(robot.camera(render::kLeftCamera).chain);
  if (chain.num_joints() != kHeadJoints)
    throw InputError(robot.file, "the left camera's chain has " +
                                     std::to_string(chain.num_joints()) +
                                     " joints; the stereo eval's gaze needs the iCub's 9");
  std::vector<double> q(kHeadJoints, 0.0);
  q[kEyesTilt] = options.eyes_tilt;
  q[kVergence] = options.vergence;
  const auto& spec = chain.joints();
  auto clamp = [&](int j) {
    q[std::size_t(j)] =
        std::clamp(q[std::size_t(j)], spec[std::size_t(j)].min, spec[std::size_t(j)].max);
  };
  const int unknown[2] = {kNeckPitch, kNeckYaw};
  // Gauss-Newton on the two neck joints with a forward-difference Jacobian; a few steps from
  // the straight head converge to well under a pixel (the map is smooth and nearly linear over
  // the workspace) unless a limit stops it.
  for (int iter = 0; iter < 12; ++iter) {
    const render::StereoRig rig = render::rig_from_head_joints(robot, q, robot.file, "gaze");
    const Vec2 r = gaze_residual(rig, target);
    if (r.norm() < 0.05) break;
    Eigen::Matrix2d jac;
    constexpr double h = 1e-6;
    for (int c = 0; c < 2; ++c) {
      std::vector<double> qh = q;
      qh[std::size_t(unknown[c])] += h;
      // A step past a limit is checked by rig_from_head_joints: step the other way there.
      double sign = 1.0;
      if (qh[std::size_t(unknown[c])] > spec[std::size_t(unknown[c])].max) {
        qh[std::size_t(unknown[c])] -= 2 * h;
        sign = -1.0;
      }
      const Vec2 rh =
          gaze_residual(render::rig_from_head_joints(robot, qh, robot.file, "gaze"), target);
      jac.col(c) = sign * (rh - r) / h;
    }
    const Vec2 step = jac.colPivHouseholderQr().solve(-r);
    if (!step.allFinite()) break;
    for (int c = 0; c < 2; ++c) {
      q[std::size_t(unknown[c])] += std::clamp(step[c], -0.3, 0.3);
      clamp(unknown[c]);
    }
  }
  return q;
}

double median_surface_distance(const AnyShape& shape, const Pose& truth,
                               const std::vector<Vec3>& points) {
  if (points.empty()) return 0.0;
  std::vector<double> d;
  d.reserve(points.size());
  for (const Vec3& p : points) {
    const Vec3 q = truth.inverse_apply(p);
    const Vec3 c = std::visit([&](const auto& s) { return s.closest(q).point; }, shape);
    d.push_back((c - q).norm());
  }
  std::sort(d.begin(), d.end());
  const std::size_t n = d.size();
  return n % 2 ? d[n / 2] : 0.5 * (d[n / 2 - 1] + d[n / 2]);
}

Scene make_stereo_scene(const std::vector<EvalObject>& objects, const robot::RobotModel& robot,
                        std::uint64_t seed, int index, const SceneOptions& scene_options,
                        const StereoSceneOptions& options) {
  // The pose draws are make_scene's, so a seed gives the same objects and poses with and
  // without --stereo; its synthetic cloud is dropped.
  Scene s = make_scene(objects, seed, index, scene_options);
  const EvalObject& obj = objects[std::size_t(s.object)];
  const double t0 = estimate::monotonic_seconds();

  const std::vector<double> head = gaze_head_joints(robot, s.truth.translation, options);
  const render::StereoRig rig = render::rig_from_head_joints(robot, head, robot.file, "gaze");
  io::Scene world;
  const grasp::EnvironmentBox& t = scene_options.workspace.table;
  world.table = {t.name, t.pose, t.size};
  const render::RenderScene drawn(world, obj.shape, obj.texture, s.truth);

  render::RenderOptions ro;
  ro.supersampling = options.supersampling;
  ro.noise_sigma = options.noise_sigma;
  // Its own stream of the scene's seed, so the pose draws above stay make_scene's.
  ro.seed = Rng(seed ^ 0x5345524545ULL).stream(std::uint64_t(index)).next_u64();
  ro.threads = options.threads;

  vision::StereoInput in;
  in.calibration = render::calibration_of(rig);
  render::RenderedView left = render::render_view(drawn, rig.left, ro, 0);
  // `ugrasp render`'s rectangle: the largest table rectangle holding the object's silhouette
  // with a margin (docs/render.md "ROI"). A drawn pose near the table's edge in the image can
  // leave no such rectangle (seed 2014 scenes 32, 56), where `ugrasp render` refuses the scene; a
  // run keeps the scene with the silhouette without the margin, else the plain largest rectangle.
  const std::string where = "eval scene " + std::to_string(index) + ": table";
  const auto silhouette = render::object_silhouette_box(left);
  const auto roi_holding = [&](int margin) {
    return render::table_roi(world.table, rig.left, render::kRoiInset, where, silhouette, margin);
  };
  std::array<int, 4> roi{};
  try {
    roi = roi_holding(render::kRoiObjectMargin);
  } catch (const InputError&) {
    try {
      roi = roi_holding(0);
    } catch (const InputError&) {
      roi = render::table_roi(world.table, rig.left, render::kRoiInset, where);
    }
  }
  in.left = to_color(std::move(left.image));
  in.right = to_color(std::move(render::render_view(drawn, rig.right, ro, 1).image));
  in.roi = {roi[0], roi[1], roi[2], roi[3]};
  in.left_camera = rig.left.pose;
  in.scene_file = "eval scene " + std::to_string(index);
  vision::StereoCloudOptions vo;
  vo.segmentation = true;
  const vision::StereoCloudResult result = vision::stereo_cloud(in, vo);

  s.stereo = true;
  s.cloud = result.cloud.points;
  s.viewpoint = in.left_camera.translation;  // the left camera centre, as `ugrasp cloud`
  s.points = int(s.cloud.size());
  s.sigma = 0.0;
  s.outlier_fraction = 0.0;
  s.outliers = 0;
  s.cloud_median_distance = median_surface_distance(obj.shape, s.truth, s.cloud);
  s.cloud_seconds = estimate::monotonic_seconds() - t0;
  return s;
}

}  // namespace ugrasp::eval
