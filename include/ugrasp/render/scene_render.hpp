// `ugrasp render` as a library call: a scene file with the object's ground-truth pose and the
// cameras' head joints (or left pose) in, a recorded stereo pair out (paper §5.1): left.png and
// right.png (renderer.hpp), calib.yaml (the pair as OpenCV's FileStorage describes it, M1 D1 M2
// D2 from the robot's cameras, R T from the eye kinematics, X_right = R X_left + T) and
// scene.yaml (the input scene with camera.calibration, images and roi filled in, truth kept,
// paths relative to the output directory).
//
// All-or-nothing: the scene, robot, object and cameras are checked and both images rendered
// before anything is written; a failure while writing removes what was written (and the
// directory when it was created here). Bad input throws InputError naming the file and field.
//
// Thread-safety: reentrant (rows are rendered on RenderOptions::threads threads). Lifetime:
// nothing is kept after the call.
#pragma once

#include <array>
#include <string>

#include "ugrasp/render/renderer.hpp"

namespace ugrasp::render {

struct RenderFilesResult {
  std::string directory;
  std::array<int, 4> roi{};       ///< table rectangle in the left image [x, y, w, h]
  double baseline = 0.0;          ///< |T|, m
  double object_pixels_left = 0;  ///< pixels labelled object in the left image
  double object_pixels_right = 0;
  double render_seconds = 0.0;  ///< wall time of the two views
};

/// Renders scene file `scene_file` into directory `out_dir` (created if missing; existing files
/// of the four names are replaced).
RenderFilesResult render_scene_files(const std::string& scene_file, const std::string& out_dir,
                                     const RenderOptions& options = {});

/// PNG bytes of an RGB image (OpenCV's encoder, default compression).
std::string encode_png(const RgbImage& image);

}  // namespace ugrasp::render
