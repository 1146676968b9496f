// The renderer's cameras: OpenCV's pinhole model with radial-tangential distortion, placed by the
// robot's eye chains (paper §5.1: the eye pose from the encoders), and the stereo calibration
// file that describes the pair.
//
// A camera's optical frame has x right, y down, z forward; `pose` maps it into the world
// (p_world = R p + t). A point X in that frame projects to the distorted pixel (OpenCV's model,
// k1, k2, p1, p2[, k3]):
//   x = X/Z, y = Y/Z, r² = x² + y², g = 1 + k1 r² + k2 r⁴ + k3 r⁶,
//   x'' = g x + 2 p1 x y + p2 (r² + 2x²),  y'' = g y + p1 (r² + 2y²) + 2 p2 x y,
//   u = fx x'' + cx,  v = fy y'' + cy   (pixel centres at whole numbers, (0, 0) top left).
// pixel_ray inverts that map by Newton's method (to 1e-14 in normalised coordinates), so a
// rendered image is really distorted and its pixels reproject exactly.
//
// Thread-safety: all functions are reentrant; the types are values. Lifetime: nothing keeps a
// reference to its arguments.
#pragma once

#include <string>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/robot/model.hpp"
#include "ugrasp/vision/calibration.hpp"

namespace ugrasp::render {

using Vec2 = Eigen::Vector2d;

/// One camera: intrinsics (robot model's) and the optical frame in the world.
struct CameraView {
  robot::CameraIntrinsics intrinsics;
  Pose pose;
};

/// The two eye cameras. X_right = R X_left + T with R, T from the two poses (calibration()).
struct StereoRig {
  CameraView left, right;
};

/// Names of the robot model's cameras the renderer uses (data/robots/icub.yaml `cameras:`).
inline constexpr const char* kLeftCamera = "left";
inline constexpr const char* kRightCamera = "right";

/// The eye cameras at the robot's head joints (rad, the eye chains' robot-joint order; for the
/// iCub torso pitch, roll, yaw, neck pitch, roll, yaw, eyes tilt, version, vergence). Throws
/// InputError(where, "'<field>' ...") when the count differs from the chains' or a joint is
/// outside its limits (by more than 1e-9 rad); `field` names the joints in messages.
StereoRig rig_from_head_joints(const robot::RobotModel& robot, const std::vector<double>& joints,
                               const std::string& where, const std::string& field);

/// The left camera at `left_pose`, the right one placed by the eye chains' stereo extrinsics at
/// all head joints zero (parallel eyes; the iCub's 68 mm baseline).
StereoRig rig_from_left_pose(const robot::RobotModel& robot, const Pose& left_pose);

/// Throws InputError(where, ...) unless the intrinsics are usable: width, height > 0, fx, fy > 0,
/// finite, and 0, 4 or 5 distortion coefficients.
void check_intrinsics(const robot::CameraIntrinsics& k, const std::string& where);

/// The distorted pixel of a point given in the camera's optical frame (Z > 0 expected).
Vec2 project_camera_point(const robot::CameraIntrinsics& k, const Vec3& p_camera);
/// The distorted pixel of a world point.
inline Vec2 project(const CameraView& c, const Vec3& p_world) {
  return project_camera_point(c.intrinsics, c.pose.inverse_apply(p_world));
}

/// The undistorted normalised coordinates (x, y) whose distorted pixel is `pixel` (Newton's
/// method; the iCub's coefficients give a monotone radial map, so the inverse is unique).
Vec2 undistort_normalised(const robot::CameraIntrinsics& k, const Vec2& pixel);
/// The unit direction, in the camera's optical frame, of the ray through `pixel`.
inline Vec3 pixel_ray(const robot::CameraIntrinsics& k, const Vec2& pixel) {
  const Vec2 n = undistort_normalised(k, pixel);
  return Vec3(n.x(), n.y(), 1.0).normalized();
}

/// Reference: the same projection by cv::projectPoints (for tests and checks).
std::vector<Vec2> project_points_opencv(const CameraView& c, const std::vector<Vec3>& p_world);

/// The pair as a calibration file describes it: M1 D1 M2 D2 from the intrinsics, R T with
/// X_right = R X_left + T, the image size of the left camera (both must match).
vision::StereoCalibration calibration_of(const StereoRig& rig);

}  // namespace ugrasp::render
