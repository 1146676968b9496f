// Pictures of a run over the left camera image, the first thing a person looks at: the particle
// set reprojected and coloured by likelihood (paper Fig. 13c and 19: red = low, blue = high), the
// chosen grasp's hand drawn where it would close, and the top grasps side by side.
//
// Drawing is OpenCV's (linked privately by ugrasp::report); points are projected with the left
// camera's intrinsics and distortion (cv::projectPoints), so overlays sit on the raw, distorted
// image. Thread-safety: the functions are reentrant. Lifetime: nothing is kept.
#pragma once

#include <string>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/estimate/scaling_series.hpp"
#include "ugrasp/robot/hand.hpp"
#include "ugrasp/shape/any_shape.hpp"

namespace ugrasp::report {

/// A camera as the pictures need it: pinhole + OpenCV distortion, and where it is.
struct PictureCamera {
  Mat3 intrinsics = Mat3::Identity();  ///< [fx s cx; 0 fy cy; 0 0 1], pixels
  std::vector<double> distortion;      ///< OpenCV order (k1, k2, p1, p2[, k3...])
  Pose camera_in_world;                ///< optical frame (x right, y down, z forward)
};

/// One grasp to draw: the palm pose (world) and its score.
struct PictureGrasp {
  Pose palm;
  Vec3 approach = Vec3::UnitZ();  ///< unit, world frame
  double score = 0.0;
};

/// What the pictures show. `particles` heaviest first (as particles.json lists them).
struct RunPictureInput {
  std::string left_image;  ///< the recorded left image (any format OpenCV reads)
  PictureCamera camera;
  const AnyShape* object = nullptr;
  std::vector<estimate::Particle> particles;
  std::vector<Vec3> cloud;            ///< measured points, world frame
  const robot::Hand* hand = nullptr;  ///< drawn in its open posture (the grasp block's `open`)
  std::vector<PictureGrasp> grasps;   ///< best first; empty = no grasp pictures
};

struct RunPictureOptions {
  /// Particles drawn (the heaviest); the rest carry little weight. Range [1, 100000].
  int max_particles = 400;
  /// Grasps in the side-by-side picture. Range [1, 8].
  int top_grasps = 4;
  /// Surface samples that outline the object at the best particle. Range [0, 100000].
  int outline_samples = 800;
};

/// Writes `<dir>/particles.png`, and when grasps are given `<dir>/grasp.png` and
/// `<dir>/top_grasps.png`; returns the file names written (relative to dir). InputError naming
/// the image when it cannot be read.
std::vector<std::string> draw_run_pictures(const RunPictureInput& in, const std::string& dir,
                                           const RunPictureOptions& options = {});

}  // namespace ugrasp::report
