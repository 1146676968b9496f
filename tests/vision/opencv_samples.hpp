// The chessboard stereo pairs opencv-doc ships (left01.jpg ... right14.jpg), used as real images.
#pragma once

#include <cstdio>
#include <string>

namespace ugrasp::vision::test {

inline const std::string kData = "/usr/share/doc/opencv-doc/examples/data/";

/// The path of "<side><i>.jpg", e.g. image("left", 3) = ".../left03.jpg".
inline std::string image(const char* side, int i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%s%02d.jpg", side, i);
  return kData + buf;
}

}  // namespace ugrasp::vision::test
