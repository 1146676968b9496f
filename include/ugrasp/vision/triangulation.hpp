// Triangulation of matched pixels of a calibrated stereo pair into the left camera frame.
//
// Both pixels are undistorted (undistort_pixels) and normalised (M⁻¹), then the point is the
// linear (DLT) solution of x_l × [I | 0]·X = 0 and x_r × [R | T]·X = 0: the right singular
// vector of the stacked 4×4 system (Hartley & Zisserman, Multiple View Geometry, 2nd ed., §12.2;
// cv::triangulatePoints solves the same system, here each row is scaled to unit norm first). A
// point is rejected when it is at infinity or not farther than `min_depth` from either camera
// along its optical axis ("behind"), farther than `max_depth`, or when its reprojection into
// either image (undistorted pixels) is farther than `max_reprojection_error` from the observed
// pixel.
//
// Thread-safety: reentrant. Lifetime: nothing is kept.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

#include "ugrasp/vision/calibration.hpp"

namespace ugrasp::vision {

struct TriangulationOptions {
  /// Largest reprojection error accepted in either image (px, undistorted). Range > 0; default
  /// 1 px. A correct match passing the 1.5 px epipolar test reprojects within about half its
  /// epipolar distance in each image (the linear solution splits the residual between the two
  /// views), so 1 px removes only pairs inconsistent with the calibration; on the 13 OpenCV
  /// sample chessboard pairs the largest corner error is 0.37 px (docs/vision.md).
  double max_reprojection_error = 1.0;
  /// Smallest depth along both optical axes (m). Range >= 0; default 0: in front of both
  /// cameras.
  double min_depth = 0.0;
  /// Largest depth along the left optical axis (m). Range > min_depth; default ∞ (off).
  double max_depth = std::numeric_limits<double>::infinity();
};

struct Triangulation {
  std::vector<Vec3> points;                // left camera frame, metres
  std::vector<std::size_t> index;          // points[k] comes from input pair index[k]
  std::vector<double> reprojection_error;  // of points[k]: the larger of the two images (px)
  std::size_t rejected_depth = 0;          // at infinity, behind a camera or beyond max_depth
  std::size_t rejected_reprojection = 0;
};

/// Triangulates left[i] <-> right[i] (distorted pixel coordinates, as detected). Throws
/// InputError("triangulate", ...) when the sizes differ or the options are out of range.
Triangulation triangulate(const StereoCalibration& calibration, const std::vector<Vec2>& left,
                          const std::vector<Vec2>& right, const TriangulationOptions& options = {});

/// The same for pixels already undistorted (undistort_pixels), e.g. to reuse them.
Triangulation triangulate_undistorted(const StereoCalibration& calibration,
                                      const std::vector<Vec2>& left_undistorted,
                                      const std::vector<Vec2>& right_undistorted,
                                      const TriangulationOptions& options = {});

}  // namespace ugrasp::vision
