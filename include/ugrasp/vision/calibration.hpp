// A calibrated stereo pair: the two pinhole cameras with OpenCV's distortion model and the rigid
// transform between them, read and written as OpenCV FileStorage YAML or XML.
//
// Convention (as cv::stereoCalibrate returns them): a point X_left in the left camera frame is
// X_right = R·X_left + T in the right camera frame (metres), so the right camera centre is
// −Rᵀ·T in the left frame and the baseline is ‖T‖. Pixels follow OpenCV: x to the right, y down,
// the centre of the top-left pixel at (0, 0). M = [fx s cx; 0 fy cy; 0 0 1]; D = (k1, k2, p1,
// p2[, k3[, k4, k5, k6[, s1..s4[, τx, τy]]]]), 4, 5, 8, 12 or 14 coefficients.
//
// File format (keys, all required): M1, D1, M2, D2, R, T as `opencv-matrix` nodes (3×3, 1×n or
// n×1, 3×3, 1×n or n×1, 3×3, 3×1 or 1×3), image_width and image_height as integers. Other keys
// (R1, P1, Q, ... from stereoRectify) are ignored. The reader is strict: a missing key, a wrong
// matrix size, a non-finite value, a camera matrix that is not [fx s cx; 0 fy cy; 0 0 1] with
// fx, fy > 0, or an R that is not a rotation gives an InputError naming the file and the key.
//
// The fundamental matrix of the pair maps an undistorted left pixel x_l (homogeneous) to its
// epipolar line F·x_l in the right image, x_rᵀ·F·x_l = 0, with F = M2⁻ᵀ·[T]×·R·M1⁻¹ (Hartley &
// Zisserman, Multiple View Geometry, 2nd ed., Eq. 9.2 with the essential matrix [T]×R, §9.6).
//
// Thread-safety: all functions are reentrant; StereoCalibration is a value type. Lifetime: no
// function keeps a reference to its arguments.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ugrasp/core/pose.hpp"

namespace ugrasp::vision {

using Vec2 = Eigen::Vector2d;

/// Largest |RᵀR − I| entry and |det R − 1| the reader accepts (7 significant digits in a
/// hand-written file; OpenCV writes 16).
inline constexpr double kRotationTolerance = 1e-6;

struct StereoCalibration {
  Mat3 M1 = Mat3::Identity();                     // left camera matrix (pixels)
  Eigen::VectorXd D1 = Eigen::VectorXd::Zero(5);  // left distortion coefficients
  Mat3 M2 = Mat3::Identity();                     // right camera matrix (pixels)
  Eigen::VectorXd D2 = Eigen::VectorXd::Zero(5);  // right distortion coefficients
  Mat3 R = Mat3::Identity();                      // X_right = R·X_left + T
  Vec3 T = Vec3::Zero();                          // metres
  int image_width = 0;                            // pixels, both cameras
  int image_height = 0;

  double baseline() const { return T.norm(); }
  /// The right camera's centre in the left camera frame, −Rᵀ·T.
  Vec3 right_centre_in_left() const { return -(R.transpose() * T); }
};

enum class CalibrationFormat { kYaml, kXml };

/// .yaml / .yml -> kYaml, .xml -> kXml (case-insensitive); anything else throws
/// InputError(path, ...).
CalibrationFormat calibration_format_from_path(const std::string& path);

/// Throws InputError(where, "key K: ...") for the first field that breaks the rules above.
void validate_stereo_calibration(const StereoCalibration& c, const std::string& where);

/// Reads and validates a FileStorage YAML or XML file (format from its content).
StereoCalibration read_stereo_calibration(const std::string& path);

/// The same from text in memory; `where` names the source in messages.
StereoCalibration parse_stereo_calibration(const std::string& text, const std::string& where);

/// The FileStorage text of `c` (validated first; doubles at full precision, so reading it back
/// gives the same numbers bit for bit).
std::string format_stereo_calibration(const StereoCalibration& c, CalibrationFormat format);

/// Writes format_stereo_calibration(c, calibration_format_from_path(path)) to `path` atomically
/// (a temporary in the same directory, then a rename). Throws InputError(path, ...) on failure.
void write_stereo_calibration(const StereoCalibration& c, const std::string& path);

/// F with x_rᵀ·F·x_l = 0 for undistorted pixel coordinates (see the header comment).
Mat3 fundamental_matrix(const StereoCalibration& c);

enum class Camera { kLeft, kRight };

/// Undistorted pixel coordinates (the ideal pinhole image under the same M) of distorted ones,
/// by OpenCV's iterative undistortPoints run to convergence (≤ 100 iterations, 1e-10).
std::vector<Vec2> undistort_pixels(const StereoCalibration& c, Camera camera,
                                   const std::vector<Vec2>& pixels);

}  // namespace ugrasp::vision
