// The perception chain of paper §5.1 on one recorded stereo pair: segmentation (GrabCut seeded with
// the table rectangle, segmentation.hpp), features and epipolar matching, triangulation
// (stereo_matching.hpp), then camera -> world: the cloud of the object in the robot's root frame
// with the left camera's pose recorded as the viewpoint, as `ugrasp cloud` writes it and the
// estimate reads it.
//
//   p_world = T_world<-left · p_left,   viewpoint = T_world<-left · 0 (the left camera centre),
//
// where T_world<-left is the scene's camera.left_pose, or the forward kinematics of the left
// camera's chain (the robot model's camera "left", e.g. the iCub's left_eye; its tip is the
// camera's optical frame, x right, y down, z forward) at camera.head_joints. The stereo
// calibration's left camera frame is taken to be that optical frame (the paper obtains the
// eye-camera transform by hand-eye calibration; a scene states the result).
//
// Undistortion is done on points, never on images: GrabCut and the detectors see the images as
// recorded, and the keypoints are undistorted before the epipolar test and triangulation.
//
// Thread-safety: reentrant (OpenCV may use its own threads inside). Lifetime: the results own
// everything; nothing refers to the inputs after a call.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/io/point_cloud.hpp"
#include "ugrasp/io/scene_file.hpp"
#include "ugrasp/robot/model.hpp"
#include "ugrasp/vision/calibration.hpp"
#include "ugrasp/vision/image.hpp"
#include "ugrasp/vision/segmentation.hpp"
#include "ugrasp/vision/stereo_matching.hpp"

namespace ugrasp::vision {

/// A stereo pair ready to process: checked against each other and against the calibration.
struct StereoInput {
  StereoCalibration calibration;
  ColorImage left, right;
  PixelRect roi;     ///< table rectangle in the left image
  Pose left_camera;  ///< the left camera's optical frame in the world
  /// Where each part came from, for messages and reports.
  std::string calibration_file, left_file, right_file, scene_file;
};

/// The left camera's pose in the world for the scene's camera block: left_pose, or the FK of
/// `model`'s camera "left" chain at head_joints. Throws InputError(scene.path, "camera...: ...")
/// when the scene has no camera block or the joint count differs from the chain's.
Pose left_camera_pose(const io::Scene& scene, const robot::RobotModel& model);

/// Reads the calibration and both images of `scene.camera` and checks them. Throws InputError
/// naming the file and the field: no camera block, a missing or undecodable file, a calibration
/// key missing or invalid, images of different sizes, images not of the calibration's
/// image_width × image_height, an ROI leaving the left image, a head_joints count that does not
/// fit the robot's left camera chain (the robot model is loaded only for head_joints).
StereoInput load_stereo_input(const io::Scene& scene);

struct StereoCloudOptions {
  /// GrabCut plus the contour rule (paper §5.1). Off (`--no-segmentation`): features over the
  /// whole images, no ROI.
  bool segmentation = true;
  SegmentationOptions segment;
  /// The right image's rectangle. Default: where the object found in the left image can appear
  /// in the right one -- the bounding box of the left mask, padded by `object_roi_margin`,
  /// transferred over [roi_min_depth, roi_max_depth] (transfer_roi). The scene gives only the
  /// left image's rectangle; the tabletop moves by its disparity (tens of pixels at 68 mm
  /// baseline), so the same rectangle cuts through an object near its edge in the right image,
  /// and the contour rule then drops it. When the left mask is empty, or this is off, the
  /// right rectangle is `transfer_right_roi`'s choice below.
  bool right_roi_from_left_object = true;
  /// Padding of the left object's bounding box before the transfer (px). Range >= 0; default 24:
  /// twice the contour band, so the object stays clear of the band in the right image.
  int object_roi_margin = 24;
  /// Used when right_roi_from_left_object is off or finds no object: false (default) the scene's
  /// left rectangle as it is; true: the left rectangle transferred over [roi_min_depth,
  /// roi_max_depth] (transfer_roi), which is wider by the disparity range and may take in
  /// background beyond the table, so that GrabCut keeps the table as foreground.
  bool transfer_right_roi = false;
  /// Depths (m, along the left optical axis) over which a left rectangle is transferred to
  /// the right image (transfer_roi). Range 0 < min < max < ∞;
  /// default [0.2, 1.0] m: everything within the iCub's reach seen from its eyes (the arm reaches
  /// about 0.6 m from the waist, the eyes are about 0.35 m above it) without the far wall, at 68 mm
  /// baseline and fx ≈ 445 px a disparity range of about 120 px.
  double roi_min_depth = 0.2;
  double roi_max_depth = 1.0;
  StereoMatchOptions matching;
  /// Neighbour support (a disparity-gradient limit, Pollard, Mayhew & Frisby 1985, in depth):
  /// a point is kept when at least half of its `support_neighbours` nearest points in the left
  /// image (other pixels) are depth-compatible with it, |z_i - z_j| <= tan(slant) * lateral +
  /// 2 sigma_z, where lateral is their separation across the line of sight and sigma_z =
  /// z^2 / (f B) * 1 px the depth change of a 1-px disparity error. A surface seen at a slant
  /// below this angle gives neighbours that pass; a wrong match on the epipolar band puts its
  /// point tens of centimetres off its neighbours' depth. Degrees in [0, 90); 0 turns it off;
  /// default 75 (docs/vision.md). Off when fewer than 3 points.
  double max_surface_slant = 75.0;
  /// Neighbours consulted per point by the support test. Range >= 1; default 4.
  int support_neighbours = 4;
};

/// Throws InputError(name, ...) for an option out of range.
void validate_stereo_cloud_options(const StereoCloudOptions& options);

/// The neighbour support test of StereoCloudOptions::max_surface_slant on points in the left
/// camera frame: removes from `tri` (points, index, reprojection_error together) every point for
/// which fewer than half of its `neighbours` nearest other points in the left image (at another
/// pixel) satisfy |z_i - z_j| <= tan(max_surface_slant) * lateral + 2 z^2 / (f B) (f = M1(0,0),
/// B the baseline, 1 px of disparity). Returns how many it removed; 0 with max_surface_slant 0
/// or fewer than 3 points. Throws InputError for max_surface_slant outside [0, 90) degrees or
/// neighbours < 1.
std::size_t drop_unsupported_points(Triangulation& tri, const StereoCalibration& calibration,
                                    double max_surface_slant, int neighbours);

struct StereoCloudCounts {
  std::size_t features_left = 0, features_right = 0;
  std::size_t left_with_candidates = 0;  ///< left features with a right feature on the line
  /// The scale test's candidate pairs and left features (StereoMatchResult).
  std::size_t rejected_scale_pairs = 0, rejected_scale = 0;
  std::size_t rejected_ratio = 0, rejected_chance = 0, rejected_left_right = 0;
  std::size_t matches = 0;
  std::size_t rejected_depth = 0, rejected_reprojection = 0;
  std::size_t rejected_support = 0;  ///< triangulated, but dropped by the neighbour support test
  std::size_t points = 0;
};

/// Wall-clock seconds per stage.
struct StereoCloudTimings {
  double segmentation = 0;   ///< both images, with the ROI transfer (0 when off)
  double features = 0;       ///< grey conversion, detection and description
  double matching = 0;       ///< undistortion and the epipolar search
  double triangulation = 0;  ///< triangulation, its tests and the transform to the world
  double total = 0;          ///< the whole stereo_cloud call
};

struct StereoCloudResult {
  /// World frame (the robot's root), metres; viewpoint = the left camera's pose.
  PointCloud cloud;
  /// The same points in the left camera frame (cloud.points[k] = left_camera · camera_points[k]).
  std::vector<Vec3> camera_points;
  Pose left_camera;
  std::optional<Segmentation> left_segmentation, right_segmentation;  ///< set when on
  /// Every feature, match and triangulation detail (left camera frame).
  StereoMatchResult match;
  StereoCloudCounts counts;
  StereoCloudTimings timings;
};

/// Runs the chain on a loaded pair. Throws InputError for options out of range; returns an
/// empty cloud (the counts say where it emptied) rather than throwing when nothing survives.
StereoCloudResult stereo_cloud(const StereoInput& input, const StereoCloudOptions& options = {});

/// load_stereo_input then stereo_cloud.
StereoCloudResult stereo_cloud(const io::Scene& scene, const StereoCloudOptions& options = {});

/// Writes the stages as PNG images into the existing directory `dir`, like the paper's Fig. 10:
/// left.png / right.png (as recorded), left_undistorted.png / right_undistorted.png (Fig. 10a),
/// left_mask.png / right_mask.png (the object's pixels, the rest black, the rectangle in green;
/// Fig. 10b; only with segmentation), left_features.png / right_features.png (Fig. 10c), and
/// matches.png (both images side by side, a line per match, green when it triangulated, red
/// when rejected; Fig. 10d). Returns the files written. Throws InputError(path, ...) when one
/// cannot be written.
std::vector<std::string> write_stereo_debug_images(const std::string& dir, const StereoInput& input,
                                                   const StereoCloudResult& result);

}  // namespace ugrasp::vision
