// Sparse stereo matching and triangulation (paper §5.1): features in both images, epipolar
// matching with the calibration, 3-D points in the left camera frame.
//
//   1. Features (SIFT by default; ORB or AKAZE) are detected and described in each image,
//      optionally only inside a mask (non-zero pixels) and a rectangle (ROI). With either,
//      detection runs on the bounding box of the allowed pixels widened by 32 px (clipped to the
//      image): the scale space of a small object costs a fraction of the whole image's, and the
//      margin holds the descriptors' support.
//   2. Keypoints are undistorted (undistort_pixels). For each left feature, the candidates are
//      the right features within `epipolar_tolerance` (1.5 px, §5.1) of its epipolar line F·x_l
//      in the right image (F from M1, M2, R, T; calibration.hpp) whose keypoint size is within
//      `max_scale_ratio` (2) of the left one's (one surface patch has nearly one image scale in
//      both eyes; a departure from the paper, see the option); the match is the candidate with
//      the nearest descriptor (L2 for SIFT, Hamming for ORB and AKAZE). A left feature with no
//      candidate has no match; several left features may match one right feature, as in the
//      paper.
//   3. A left-right check (on by default, see the option: the left feature must also be the
//      nearest descriptor among the left features whose pairing with that right feature passes
//      the same tests) and, off by default to stay with the paper, an a-contrario test (the
//      descriptor distance below what 5 % of the pairs of unrelated features reach,
//      `chance_quantile`) and Lowe's ratio test (nearest / second nearest candidate distance <
//      ratio; a lone candidate passes).
//   4. The matches are triangulated (triangulation.hpp) with its depth and reprojection tests.
//
// Thread-safety: reentrant (OpenCV may use its own threads inside). Lifetime: the images and
// masks are only read during the call.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "ugrasp/vision/calibration.hpp"
#include "ugrasp/vision/image.hpp"
#include "ugrasp/vision/triangulation.hpp"

namespace ugrasp::vision {

enum class FeatureType { kSift, kOrb, kAkaze };

/// "sift", "orb", "akaze" -> the type; anything else throws InputError(where, ...).
FeatureType parse_feature_type(const std::string& text, const std::string& where);
const char* feature_type_name(FeatureType type);

/// One image of the pair with where to look for features.
struct StereoView {
  GrayImageView image;
  /// Features only where mask != 0; same size as the image. Empty: everywhere.
  GrayImageView mask;
  /// Features only inside this rectangle (within the image). Combined with the mask.
  std::optional<PixelRect> roi;
};

struct StereoMatchOptions {
  FeatureType features = FeatureType::kSift;
  /// Largest distance of a right feature from the left feature's epipolar line (px, in the
  /// undistorted right image). Range > 0; default 1.5 px (paper §5.1).
  double epipolar_tolerance = 1.5;
  /// Largest ratio of the two keypoint sizes (larger / smaller) of a candidate pair; 0 turns
  /// the test off. Default 2 (one octave of the detectors' scale space), a departure from paper
  /// §5.1. The two eyes see a surface patch from directions only B/z apart (68 mm at 0.3-0.6 m:
  /// 6-13°), so its image scale differs little between them: even at the 75° slant of the
  /// neighbour support test (stereo_cloud.hpp) the foreshortening along one axis changes by
  /// cos(62°)/cos(75°) = 1.8 at most, the blob scale (both axes) by its square root, 1.35.
  /// A pair a whole octave apart is not one surface patch: on the rendered scenes these are
  /// features on an occluding contour (the ball's rim, where each eye sees a different limb
  /// and the blob is cut by the silhouette) and wrong partners on the epipolar band
  /// (docs/vision.md: 16 of the 41 points more than 5 mm off the surface, 1 of 165 within).
  double max_scale_ratio = 2.0;
  /// Optional a-contrario test (after Rabin, Delon & Gousseau, "A contrario matching of
  /// SIFT-like descriptors", ICPR 2008): the match's descriptor distance must be below the
  /// `chance_quantile` quantile of the distances between unrelated features, estimated from all
  /// left x right feature pairs (of n_r right features at most one is a left feature's partner,
  /// so nearly all pairs are unrelated; up to 20000 pairs, sampled evenly). A match no closer
  /// than 1 unrelated pair in 20 is what the nearest descriptor on an epipolar band gives when
  /// the true partner was not detected. Range [0, 1); 0 (the default, as in the paper) turns it
  /// off. Off by default because a repeated texture makes unrelated features alike: on the
  /// glue stick's checker the correct matches are no closer than chance and 10 points fall to
  /// 6 (docs/vision.md); on the box scenes it removes the last outliers (largest distance to
  /// the surface 35 mm -> 7 mm).
  double chance_quantile = 0.0;
  /// Lowe's ratio test threshold in (0, 1]; 0 (the default, as in the paper) turns it off.
  /// Lowe (IJCV 2004) recommends 0.8 for SIFT.
  double ratio = 0.0;
  /// Keep only matches whose left feature is also the right feature's best left candidate.
  /// Default on, a departure from paper §5.1 (which has no such check): on the rendered scenes
  /// of data/scenes, whose printed and checkered textures repeat along the epipolar lines, the
  /// paper's rule alone leaves the median point 2-45 mm from the object's surface (box, glue
  /// stick, ball; 7 scenes) and a third to a half of the points more than 1 cm off, beyond the
  /// estimate's 20 % trimming; with the check every median is <= 4.5 mm and 70-94 % of the
  /// points lie within 1 cm, at 40-60 % of the points (docs/vision.md). Off gives the paper's rule.
  bool left_right_check = true;
  /// Strongest features kept per image (by detector response). 0 (the default): SIFT and AKAZE
  /// keep all, ORB keeps 5000 (its own default of 500 is too sparse for a cloud).
  int max_features = 0;
  TriangulationOptions triangulation;
};

struct StereoMatch {
  Vec2 left, right;               // keypoint positions as detected (distorted pixels)
  std::size_t left_feature = 0;   // index into StereoMatchResult::keypoints_left
  std::size_t right_feature = 0;  // index into keypoints_right
  double descriptor_distance = 0;
  double epipolar_distance = 0;  // px, in the undistorted right image
};

/// Wall-clock seconds per stage of match_stereo.
struct StereoMatchTimings {
  double features = 0;       ///< detection and description, both images
  double matching = 0;       ///< undistortion and the epipolar search
  double triangulation = 0;  ///< triangulation and its tests
};

struct StereoMatchResult {
  std::vector<Vec2> keypoints_left, keypoints_right;  // every feature detected (pixels)
  /// Left features with >= 1 right feature on the line that passes the scale test.
  std::size_t left_with_candidates = 0;
  /// Candidate pairs (a left feature, a right feature within the epipolar tolerance of its
  /// line) the scale test dropped, and the left features that lost all their candidates to it
  /// (not in left_with_candidates). Each left feature of left_with_candidates ends in one of
  /// rejected_ratio, rejected_chance, rejected_left_right or matches.
  std::size_t rejected_scale_pairs = 0, rejected_scale = 0;
  std::size_t rejected_ratio = 0;       // by the ratio test
  std::size_t rejected_left_right = 0;  // by the left-right check
  std::size_t rejected_chance = 0;      // by the a-contrario test (chance_quantile)
  double chance_distance = 0;           // its threshold (descriptor distance), 0 when off
  std::vector<StereoMatch> matches;     // what survived the epipolar test (and the options)
  /// Points for matches[triangulation.index[k]], left camera frame, metres.
  Triangulation triangulation;
  StereoMatchTimings timings;
};

/// Matches and triangulates one stereo pair. Throws InputError when an image is empty or its
/// size differs from the calibration's, a mask's size differs from its image's, an ROI leaves
/// the image, or an option is out of range ("left image", "right mask", "roi", option names).
StereoMatchResult match_stereo(const StereoView& left, const StereoView& right,
                               const StereoCalibration& calibration,
                               const StereoMatchOptions& options = {});

/// The same on two image files (read_gray_image), over the whole images.
StereoMatchResult match_stereo(const std::string& left_path, const std::string& right_path,
                               const StereoCalibration& calibration,
                               const StereoMatchOptions& options = {});

}  // namespace ugrasp::vision
