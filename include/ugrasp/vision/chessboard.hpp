// Stereo calibration from chessboard pairs (what `ugrasp calibrate` runs).
//
// Per image: cv::findChessboardCorners (adaptive threshold + image normalisation, OpenCV's
// defaults) then cv::cornerSubPix (a 15×15 window, 30 iterations or 0.01 px; see
// ChessboardSpec::subpix_half_window). Per camera: cv::calibrateCamera over every image of that
// camera in which the board was found (k1, k2, p1, p2, k3 free). Then cv::stereoCalibrate over the
// pairs in which both images show the board, with the intrinsics fixed (CALIB_FIX_INTRINSIC): each
// camera's intrinsics come from all its views, and R, T from the pairs, so a pair where only one
// side detects still helps that side. The board's corner (i, j) is at (i·square, j·square, 0) on
// the board, so T comes out in the unit of `square` (metres here).
//
// Thread-safety: reentrant (OpenCV may use its own threads inside). Lifetime: nothing is kept.
#pragma once

#include <string>
#include <vector>

#include "ugrasp/vision/calibration.hpp"
#include "ugrasp/vision/image.hpp"

namespace ugrasp::vision {

struct ChessboardSpec {
  /// Inner corners per row and per column. Range >= 2 each, cols != rows (a square grid has no
  /// defined orientation, so the two cameras could number its corners differently); default
  /// 9×6 (OpenCV's sample boards).
  int cols = 9;
  int rows = 6;
  /// Side of one square (m). Range > 0; default 25 mm (OpenCV's sample boards).
  double square = 0.025;
  /// Half side of cornerSubPix's search window (px): the window is (2h + 1)². Range >= 1;
  /// default 7. OpenCV's stereo_calib sample uses 11; on its own sample pairs (squares of
  /// 30-45 px) that gives a stereo RMS of 0.45 px and corners up to 9 mm off the board plane,
  /// 7 gives 0.20 px and 0.45 mm, 5 gives 0.22 px, 3 gives 0.26 px (docs/vision.md).
  int subpix_half_window = 7;
};

/// Throws InputError(where, ...) when `board` breaks the ranges above.
void validate_chessboard(const ChessboardSpec& board, const std::string& where);

/// "COLSxROWS" (e.g. "9x6") -> cols, rows; the square is left at its default. Throws
/// InputError(where, ...) for anything else or a board validate_chessboard rejects.
ChessboardSpec parse_board_size(const std::string& text, const std::string& where);

/// The cols·rows inner corners with sub-pixel refinement, row by row (OpenCV's order), in
/// distorted pixel coordinates; empty when the whole board is not found.
std::vector<Vec2> find_chessboard(const GrayImageView& image, const ChessboardSpec& board);

struct StereoCalibrationOptions {
  ChessboardSpec board;
  /// Pairs in which both images must show the board. Range >= 1; default 3: the fewest views
  /// with which calibrateCamera's planar initialisation (Zhang 2000) constrains all five
  /// intrinsics; fewer throws InputError.
  int min_pairs = 3;
};

struct PairReport {
  std::string left, right;  // the labels (file names) given
  bool left_found = false, right_found = false;
  bool used() const { return left_found && right_found; }
};

struct StereoCalibrationResult {
  StereoCalibration calibration;
  double rms = 0;        // stereoCalibrate's RMS reprojection error over both cameras (px)
  double rms_left = 0;   // calibrateCamera's RMS for the left camera (px)
  double rms_right = 0;  // and for the right
  std::vector<PairReport> pairs;
  int pairs_used = 0;  // pairs with the board in both images
  int views_left = 0;  // left images with the board (used for the left intrinsics)
  int views_right = 0;
};

/// Calibrates from images in memory; left[i] and right[i] form pair i, labelled labels_left[i]
/// and labels_right[i] in reports and messages. Throws InputError when the counts differ, an
/// image size differs from the first left image's (naming its label), or fewer than
/// `min_pairs` pairs show the board.
StereoCalibrationResult calibrate_stereo(const std::vector<GrayImage>& left,
                                         const std::vector<GrayImage>& right,
                                         const std::vector<std::string>& labels_left,
                                         const std::vector<std::string>& labels_right,
                                         const StereoCalibrationOptions& options = {});

/// The same from image files (read_gray_image; a missing file throws InputError naming it).
StereoCalibrationResult calibrate_stereo(const std::vector<std::string>& left_paths,
                                         const std::vector<std::string>& right_paths,
                                         const StereoCalibrationOptions& options = {});

}  // namespace ugrasp::vision
