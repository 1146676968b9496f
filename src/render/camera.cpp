// The renderer's cameras (include/ugrasp/render/camera.hpp).
#include "ugrasp/render/camera.hpp"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "ugrasp/core/error.hpp"

namespace ugrasp::render {
namespace {

struct Coeffs {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
};

Coeffs coeffs(const robot::CameraIntrinsics& k) {
  Coeffs c;
  const auto& d = k.distortion;
  if (d.size() >= 4) c.k1 = d[0], c.k2 = d[1], c.p1 = d[2], c.p2 = d[3];
  if (d.size() >= 5) c.k3 = d[4];
  return c;
}

// The distortion map of normalised coordinates, and its Jacobian when j is given.
Vec2 distort(const Coeffs& c, double x, double y, Eigen::Matrix2d* j = nullptr) {
  const double r2 = x * x + y * y;
  const double g = 1.0 + r2 * (c.k1 + r2 * (c.k2 + r2 * c.k3));
  const Vec2 out(g * x + 2.0 * c.p1 * x * y + c.p2 * (r2 + 2.0 * x * x),
                 g * y + c.p1 * (r2 + 2.0 * y * y) + 2.0 * c.p2 * x * y);
  if (j) {
    const double dg = c.k1 + r2 * (2.0 * c.k2 + 3.0 * r2 * c.k3);  // dg/d(r²)
    const double gx = 2.0 * x * dg, gy = 2.0 * y * dg;
    (*j)(0, 0) = g + x * gx + 2.0 * c.p1 * y + 6.0 * c.p2 * x;
    (*j)(0, 1) = x * gy + 2.0 * c.p1 * x + 2.0 * c.p2 * y;
    (*j)(1, 0) = y * gx + 2.0 * c.p1 * x + 2.0 * c.p2 * y;
    (*j)(1, 1) = g + y * gy + 6.0 * c.p1 * y + 2.0 * c.p2 * x;
  }
  return out;
}

const robot::Camera& find_camera(const robot::RobotModel& robot, const char* name) {
  const robot::Camera& c = robot.camera(name);
  check_intrinsics(c.intrinsics, robot.file + ": cameras." + name);
  return c;
}

}  // namespace

void check_intrinsics(const robot::CameraIntrinsics& k, const std::string& where) {
  if (k.width <= 0 || k.height <= 0) throw InputError(where, "width and height must be > 0");
  if (!(k.fx > 0 && k.fy > 0 && std::isfinite(k.fx) && std::isfinite(k.fy) && std::isfinite(k.cx) &&
        std::isfinite(k.cy)))
    throw InputError(where, "fx, fy must be positive and fx, fy, cx, cy finite");
  const std::size_t n = k.distortion.size();
  if (n != 0 && n != 4 && n != 5)
    throw InputError(where,
                     "distortion must have 0, 4 or 5 coefficients (k1, k2, p1, p2[, k3]), "
                     "got " +
                         std::to_string(n));
  for (double d : k.distortion)
    if (!std::isfinite(d)) throw InputError(where, "distortion coefficients must be finite");
}

Vec2 project_camera_point(const robot::CameraIntrinsics& k, const Vec3& p) {
  const Vec2 d = distort(coeffs(k), p.x() / p.z(), p.y() / p.z());
  return {k.fx * d.x() + k.cx, k.fy * d.y() + k.cy};
}

Vec2 undistort_normalised(const robot::CameraIntrinsics& k, const Vec2& pixel) {
  const Coeffs c = coeffs(k);
  const Vec2 target((pixel.x() - k.cx) / k.fx, (pixel.y() - k.cy) / k.fy);
  Vec2 x = target;
  for (int it = 0; it < 50; ++it) {
    Eigen::Matrix2d j;
    const Vec2 r = distort(c, x.x(), x.y(), &j) - target;
    const Vec2 step = j.partialPivLu().solve(r);
    x -= step;
    if (step.squaredNorm() < 1e-28) break;
  }
  return x;
}

StereoRig rig_from_head_joints(const robot::RobotModel& robot, const std::vector<double>& joints,
                               const std::string& where, const std::string& field) {
  StereoRig rig;
  const char* names[2] = {kLeftCamera, kRightCamera};
  CameraView* views[2] = {&rig.left, &rig.right};
  for (int i = 0; i < 2; ++i) {
    const robot::Camera& cam = find_camera(robot, names[i]);
    const robot::KinematicChain& chain = robot.chain(cam.chain);
    if (static_cast<int>(joints.size()) != chain.num_joints()) {
      std::string list;
      for (const auto& j : chain.joints()) list += (list.empty() ? "" : ", ") + j.name;
      throw InputError(where, "'" + field + "' has " + std::to_string(joints.size()) +
                                  " values; chain " + cam.chain + " has " +
                                  std::to_string(chain.num_joints()) + " joints (" + list +
                                  ", rad)");
    }
    robot::JointVector q(chain.num_joints());
    for (int j = 0; j < chain.num_joints(); ++j) q[j] = joints[static_cast<std::size_t>(j)];
    for (int j = 0; j < chain.num_joints(); ++j) {
      const robot::JointSpec& s = chain.joints()[static_cast<std::size_t>(j)];
      if (!(q[j] >= s.min - 1e-9 && q[j] <= s.max + 1e-9))
        throw InputError(where, "'" + field + "[" + std::to_string(j) + "]' (" + s.name + " = " +
                                    std::to_string(q[j]) + " rad) is outside its limits [" +
                                    std::to_string(s.min) + ", " + std::to_string(s.max) + "]");
    }
    if (chain.constraint_violation(q) > 1e-9)
      throw InputError(where, "'" + field + "' breaks a joint constraint of chain " + cam.chain +
                                  " (e.g. an eye pan, version +- vergence/2, beyond its limits)");
    views[i]->intrinsics = cam.intrinsics;
    views[i]->pose = chain.tip_pose(q);
  }
  return rig;
}

StereoRig rig_from_left_pose(const robot::RobotModel& robot, const Pose& left_pose) {
  const robot::Camera& l = find_camera(robot, kLeftCamera);
  const robot::Camera& r = find_camera(robot, kRightCamera);
  const robot::KinematicChain& lc = robot.chain(l.chain);
  const robot::KinematicChain& rc = robot.chain(r.chain);
  const Pose left0 = lc.tip_pose(robot::JointVector::Zero(lc.num_joints()));
  const Pose right0 = rc.tip_pose(robot::JointVector::Zero(rc.num_joints()));
  StereoRig rig;
  rig.left = {l.intrinsics, left_pose};
  rig.right = {r.intrinsics, left_pose * (left0.inverse() * right0)};
  return rig;
}

std::vector<Vec2> project_points_opencv(const CameraView& c, const std::vector<Vec3>& p_world) {
  if (p_world.empty()) return {};
  std::vector<cv::Point3d> obj(p_world.size());
  for (std::size_t i = 0; i < p_world.size(); ++i) {
    const Vec3 p = c.pose.inverse_apply(p_world[i]);
    obj[i] = {p.x(), p.y(), p.z()};
  }
  const robot::CameraIntrinsics& k = c.intrinsics;
  const cv::Matx33d m(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  cv::Mat d(1, static_cast<int>(k.distortion.size()), CV_64F);
  for (std::size_t i = 0; i < k.distortion.size(); ++i)
    d.at<double>(0, static_cast<int>(i)) = k.distortion[i];
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), m,
                    k.distortion.empty() ? cv::Mat() : d, img);
  std::vector<Vec2> out(img.size());
  for (std::size_t i = 0; i < img.size(); ++i) out[i] = {img[i].x, img[i].y};
  return out;
}

vision::StereoCalibration calibration_of(const StereoRig& rig) {
  vision::StereoCalibration c;
  auto fill = [](const robot::CameraIntrinsics& k, Mat3& m, Eigen::VectorXd& d) {
    m << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1;
    d = Eigen::VectorXd::Zero(
        std::max<Eigen::Index>(5, static_cast<Eigen::Index>(k.distortion.size())));
    for (std::size_t i = 0; i < k.distortion.size(); ++i)
      d[static_cast<Eigen::Index>(i)] = k.distortion[i];
  };
  fill(rig.left.intrinsics, c.M1, c.D1);
  fill(rig.right.intrinsics, c.M2, c.D2);
  const Pose right_from_left = rig.right.pose.inverse() * rig.left.pose;
  c.R = right_from_left.matrix();
  c.T = right_from_left.translation;
  c.image_width = rig.left.intrinsics.width;
  c.image_height = rig.left.intrinsics.height;
  return c;
}

}  // namespace ugrasp::render
