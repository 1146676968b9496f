// Links the installed ugrasp and uses it as a robotics lab would: exits non-zero on any mismatch.
#include <cmath>
#include <cstdio>
#include <ugrasp/core/pose.hpp>
#include <ugrasp/io/parse.hpp>
#include <ugrasp/shape/sphere.hpp>
#include <ugrasp/version.hpp>

int main() {
  using namespace ugrasp;
  const Sphere ball(0.02);
  const Pose pose = io::parse_pose("-0.3,0.1,0.0,1,0,0,0", "pose");
  const Vec3 eye(0, 0, 0.35);
  const Vec3 q = pose.inverse_apply(Vec3(-0.3, 0.1, 0.05));
  const SurfacePoint p = ball.closest_visible(q, pose.inverse_apply(eye));
  const double err = (pose * p.point - Vec3(-0.3, 0.1, 0.02)).norm();
  std::printf("ugrasp %s: closest visible point error %.3g m\n", kVersion, err);
  return p.found && err < 1e-12 ? 0 : 1;
}
