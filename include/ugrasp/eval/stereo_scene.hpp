// Stereo evaluation scenes (`ugrasp eval --stereo`, paper §5.1): the scene make_scene draws (same
// object, resting pose, yaw; scenes.hpp), rendered through the iCub's two eye cameras
// (render/renderer.hpp) and turned into a cloud by the perception chain with segmentation on
// (vision/stereo_cloud.hpp), in the robot's root frame with the left camera centre as viewpoint,
// as `ugrasp cloud` writes it. The synthetic cloud's point count, noise and outlier draws do not
// apply: the cloud is whatever the chain finds.
//
// Cameras: the head gazes at the object as in the bundled scenes (data/scenes/*/render.yaml):
// torso upright, eyes tilted -0.6108 rad (near the -35 deg limit), version 0, vergence 0.1396 rad
// (8 deg); the neck pitch and yaw are solved (Gauss-Newton, clamped to the joint limits) so that
// the object's centre projects, averaged over both cameras, onto the principal points. The table
// rectangle for GrabCut is `ugrasp render`'s, render::scene_table_roi (the largest table rectangle
// holding the object's silhouette with a margin; docs/render.md "ROI").
//
// Determinism: the sensor noise seed is drawn from Rng(seed).stream(index), the renderer and the
// chain do not depend on the thread count, so a scene is fully determined by (objects, seed,
// index, options) like a synthetic one.
//
// Thread-safety: reentrant; may run concurrently. Lifetime: the returned Scene is a value.
// OpenCV stays in the sources (render and vision are linked, their headers are OpenCV-free).
#pragma once

#include <cstdint>
#include <vector>

#include "ugrasp/eval/scenes.hpp"
#include "ugrasp/robot/model.hpp"

namespace ugrasp::eval {

/// Fewer cloud points than this: the scene is a "too few points" row (no estimate, no grasp).
inline constexpr int kMinStereoPoints = 8;

struct StereoSceneOptions {
  /// Renderer rays per pixel per axis and sensor noise (grey levels): the renderer's defaults.
  int supersampling = 2;
  double noise_sigma = 2.0;
  /// Fixed head joints of the gaze (rad); see the header comment.
  double eyes_tilt = -0.6108, vergence = 0.1396;
  /// Render threads, 0 = all cores. Does not change the images.
  unsigned threads = 0;
};

/// The head joints (the eye chains' order: torso pitch, roll, yaw, neck pitch, roll, yaw, eyes
/// tilt, version, vergence) that look at `target` (world), see the header comment.
std::vector<double> gaze_head_joints(const robot::RobotModel& robot, const Vec3& target,
                                     const StereoSceneOptions& options = {});

/// Median distance (m) of `points` (world) to the surface of `shape` at `truth`; 0 when empty.
double median_surface_distance(const AnyShape& shape, const Pose& truth,
                               const std::vector<Vec3>& points);

/// Scene `index` of `seed`, drawn by make_scene, with its cloud replaced by the perception
/// chain's on the rendered pair (Scene::stereo set). `robot` must have the cameras "left" and
/// "right" on eye chains (data/robots/icub.yaml).
Scene make_stereo_scene(const std::vector<EvalObject>& objects, const robot::RobotModel& robot,
                        std::uint64_t seed, int index, const SceneOptions& scene_options = {},
                        const StereoSceneOptions& options = {});

}  // namespace ugrasp::eval
