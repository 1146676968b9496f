// Fixtures shared by the vision tests.
#pragma once

#include "ugrasp/vision/calibration.hpp"

namespace ugrasp::vision::test {

/// An ideal rectified pair: the iCub's focal length, no distortion, the right camera 68 mm to
/// the left camera's right (T = (-0.068, 0, 0)), 640 x 480.
inline StereoCalibration parallel_pair() {
  StereoCalibration c;
  c.M1 << 445, 0, 320, 0, 445, 240, 0, 0, 1;
  c.M2 = c.M1;
  c.T = Vec3(-0.068, 0, 0);
  c.image_width = 640;
  c.image_height = 480;
  return c;
}

}  // namespace ugrasp::vision::test
