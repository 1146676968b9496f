// The stereo perception chain on a scene's recorded pair, and its debug images.
#include "ugrasp/vision/stereo_cloud.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "cv_bridge.hpp"
#include "ugrasp/core/error.hpp"

namespace ugrasp::vision {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// Throws InputError(file, ...) from an error of the library's own naming ("left image: ...").
[[noreturn]] void rethrow_named(const InputError& e, const StereoInput& in) {
  const std::string msg = e.what();
  if (msg.rfind("left ", 0) == 0) throw InputError(in.left_file, msg);
  if (msg.rfind("right ", 0) == 0) throw InputError(in.right_file, msg);
  throw e;
}

cv::Mat bgr_of(const ColorImage& image) {
  cv::Mat bgr;
  cv::cvtColor(detail::to_mat(image), bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

void write_bgr(const std::string& path, const cv::Mat& bgr, std::vector<std::string>& written) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr);
  } catch (const cv::Exception& e) {
    throw InputError(path, "cannot write the PNG: " + e.err);
  }
  if (!ok) throw InputError(path, "cannot write the PNG");
  written.push_back(path);
}

cv::Mat undistorted(const cv::Mat& bgr, const Mat3& M, const Eigen::VectorXd& D) {
  cv::Mat d(1, static_cast<int>(D.size()), CV_64F);
  for (int i = 0; i < d.cols; ++i) d.at<double>(0, i) = D(i);
  cv::Mat out;
  cv::undistort(bgr, out, detail::to_cv(M), d);
  return out;
}

cv::Mat masked(const cv::Mat& bgr, const Segmentation& s) {
  cv::Mat out(bgr.size(), bgr.type(), cv::Scalar(0, 0, 0));
  const cv::Mat mask(s.mask.height, s.mask.width, CV_8UC1,
                     const_cast<std::uint8_t*>(s.mask.pixels.data()));
  bgr.copyTo(out, mask);
  cv::rectangle(out, cv::Rect(s.roi.x, s.roi.y, s.roi.width, s.roi.height), cv::Scalar(0, 255, 0),
                1);
  return out;
}

cv::Mat with_features(const cv::Mat& bgr, const std::vector<Vec2>& k) {
  cv::Mat out = bgr.clone();
  for (const Vec2& p : k)
    cv::circle(
        out, cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))),
        3, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  return out;
}

}  // namespace

Pose left_camera_pose(const io::Scene& scene, const robot::RobotModel& model) {
  if (!scene.camera) throw InputError(scene.path, "camera: missing (no recorded stereo pair)");
  const io::SceneCamera& cam = *scene.camera;
  if (cam.left_pose) return *cam.left_pose;
  const robot::Camera& left = model.camera("left");
  const robot::KinematicChain& chain = model.chain(left.chain);
  if (static_cast<int>(cam.head_joints.size()) != chain.num_joints())
    throw InputError(scene.path, "camera.head_joints: " + std::to_string(cam.head_joints.size()) +
                                     " values, the chain " + chain.name() + " of camera 'left' (" +
                                     model.file + ") has " + std::to_string(chain.num_joints()) +
                                     " joints");
  robot::JointVector q(chain.num_joints());
  for (int i = 0; i < chain.num_joints(); ++i) q(i) = cam.head_joints[static_cast<std::size_t>(i)];
  return chain.tip_pose(q);
}

StereoInput load_stereo_input(const io::Scene& scene) {
  if (!scene.camera) throw InputError(scene.path, "camera: missing (no recorded stereo pair)");
  const io::SceneCamera& cam = *scene.camera;
  if (cam.calibration.empty() || cam.left_image.empty() || cam.right_image.empty())
    throw InputError(scene.path,
                     "camera: records no stereo pair (give calibration, images and roi)");
  StereoInput in;
  in.scene_file = scene.path;
  in.calibration_file = cam.calibration;
  in.left_file = cam.left_image;
  in.right_file = cam.right_image;
  // Everything is read and checked before anything is computed.
  in.calibration = read_stereo_calibration(cam.calibration);
  in.left = read_color_image(cam.left_image);
  in.right = read_color_image(cam.right_image);
  if (in.right.width != in.left.width || in.right.height != in.left.height)
    throw InputError(cam.right_image, "is " + size_text(in.right.width, in.right.height) +
                                          ", the left image " + cam.left_image + " is " +
                                          size_text(in.left.width, in.left.height));
  if (in.left.width != in.calibration.image_width || in.left.height != in.calibration.image_height)
    throw InputError(cam.calibration,
                     "keys image_width, image_height: the calibration is for " +
                         size_text(in.calibration.image_width, in.calibration.image_height) +
                         ", the images (" + cam.left_image + ") are " +
                         size_text(in.left.width, in.left.height));
  in.roi = {cam.roi[0], cam.roi[1], cam.roi[2], cam.roi[3]};
  if (!in.roi.inside(in.left.width, in.left.height))
    throw InputError(
        scene.path, "camera.roi: [" + std::to_string(in.roi.x) + ", " + std::to_string(in.roi.y) +
                        ", " + std::to_string(in.roi.width) + ", " + std::to_string(in.roi.height) +
                        "] leaves the " + size_text(in.left.width, in.left.height) +
                        " left image " + cam.left_image);
  if (cam.left_pose) {
    in.left_camera = *cam.left_pose;
  } else {
    const robot::RobotModel model = robot::load_robot_model(scene.robot);
    in.left_camera = left_camera_pose(scene, model);
  }
  return in;
}

void validate_stereo_cloud_options(const StereoCloudOptions& o) {
  if (!(o.object_roi_margin >= 0)) throw InputError("object_roi_margin", "must be >= 0 px");
  validate_segmentation_options(o.segment);
  if (!(o.roi_min_depth > 0) || !std::isfinite(o.roi_min_depth))
    throw InputError("roi_min_depth", "must be a positive, finite depth in metres");
  if (!(o.roi_max_depth > o.roi_min_depth) || !std::isfinite(o.roi_max_depth))
    throw InputError("roi_max_depth", "must be finite and above roi_min_depth");
  if (!(o.max_surface_slant >= 0 && o.max_surface_slant < 90))
    throw InputError("max_surface_slant", "must be in [0, 90) degrees (0: off)");
  if (o.support_neighbours < 1) throw InputError("support_neighbours", "must be >= 1");
}

namespace {

// The bounding box of a mask's non-zero pixels grown by `margin` and clipped to the image;
// nothing when the mask is empty.
std::optional<PixelRect> mask_bounding_box(const GrayImage& mask, int margin) {
  const cv::Rect box = cv::boundingRect(detail::to_mat(mask.view()));
  if (box.area() == 0) return std::nullopt;
  const int x0 = std::max(0, box.x - margin), y0 = std::max(0, box.y - margin);
  const int x1 = std::min(mask.width, box.x + box.width + margin);
  const int y1 = std::min(mask.height, box.y + box.height + margin);
  return PixelRect{x0, y0, x1 - x0, y1 - y0};
}

}  // namespace

std::size_t drop_unsupported_points(Triangulation& tri, const StereoCalibration& c,
                                    double max_surface_slant, int neighbours) {
  if (!(max_surface_slant >= 0 && max_surface_slant < 90))
    throw InputError("max_surface_slant", "must be in [0, 90) degrees (0: off)");
  if (neighbours < 1) throw InputError("support_neighbours", "must be >= 1");
  const std::size_t n = tri.points.size();
  if (max_surface_slant <= 0 || n < 3) return 0;
  const double tan_slant = std::tan(max_surface_slant * std::numbers::pi / 180.0);
  const double f = c.M1(0, 0), fb = f * c.baseline();
  std::vector<Vec2> xy(n);  // normalised left image coordinates
  for (std::size_t i = 0; i < n; ++i) xy[i] = tri.points[i].head<2>() / tri.points[i].z();
  std::vector<bool> keep(n, false);
  std::vector<std::pair<double, std::size_t>> near;
  for (std::size_t i = 0; i < n; ++i) {
    near.clear();
    for (std::size_t j = 0; j < n; ++j) {
      const double d = (xy[i] - xy[j]).norm();
      if (j != i && d * f > 1.0) near.push_back({d, j});  // another pixel, not a twin keypoint
    }
    const std::size_t k = std::min(near.size(), static_cast<std::size_t>(neighbours));
    std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k), near.end());
    std::size_t compatible = 0;
    for (std::size_t a = 0; a < k; ++a) {
      const double zi = tri.points[i].z(), zj = tri.points[near[a].second].z();
      const double z = 0.5 * (zi + zj);
      const double sigma_z = z * z / fb;  // Eq.: dz = z^2 / (f B) dd, dd = 1 px
      compatible += std::abs(zi - zj) <= tan_slant * near[a].first * z + 2 * sigma_z;
    }
    keep[i] = k > 0 && 2 * compatible >= k;
  }
  Triangulation out;
  out.rejected_depth = tri.rejected_depth;
  out.rejected_reprojection = tri.rejected_reprojection;
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    out.points.push_back(tri.points[i]);
    out.index.push_back(tri.index[i]);
    out.reprojection_error.push_back(tri.reprojection_error[i]);
  }
  const std::size_t dropped = n - out.points.size();
  tri = std::move(out);
  return dropped;
}

StereoCloudResult stereo_cloud(const StereoInput& in, const StereoCloudOptions& o) {
  validate_stereo_cloud_options(o);
  const Clock::time_point start = Clock::now();
  StereoCloudResult r;
  r.left_camera = in.left_camera;

  Clock::time_point t0 = Clock::now();
  if (o.segmentation) {
    try {
      r.left_segmentation = segment_object(in.left, in.roi, o.segment);
      PixelRect right_roi = o.transfer_right_roi ? transfer_roi(in.calibration, in.roi,
                                                                o.roi_min_depth, o.roi_max_depth)
                                                 : in.roi;
      if (o.right_roi_from_left_object) {
        if (const auto box = mask_bounding_box(r.left_segmentation->mask, o.object_roi_margin))
          right_roi = transfer_roi(in.calibration, *box, o.roi_min_depth, o.roi_max_depth);
      }
      r.right_segmentation = segment_object(in.right, right_roi, o.segment);
    } catch (const InputError& e) {
      std::string msg = e.what();
      if (msg.rfind("roi: ", 0) == 0) msg = msg.substr(5);
      throw InputError(in.scene_file, "camera.roi: " + msg);
    }
  }
  r.timings.segmentation = o.segmentation ? seconds_since(t0) : 0.0;

  t0 = Clock::now();
  const GrayImage gl = to_gray(in.left), gr = to_gray(in.right);
  const double gray_seconds = seconds_since(t0);
  StereoView lv, rv;
  lv.image = gl.view();
  rv.image = gr.view();
  if (o.segmentation) {
    lv.mask = r.left_segmentation->mask.view();
    rv.mask = r.right_segmentation->mask.view();
  }
  try {
    r.match = match_stereo(lv, rv, in.calibration, o.matching);
  } catch (const InputError& e) {
    rethrow_named(e, in);
  }
  r.timings.features = gray_seconds + r.match.timings.features;
  r.timings.matching = r.match.timings.matching;

  t0 = Clock::now();
  r.counts.rejected_support = drop_unsupported_points(r.match.triangulation, in.calibration,
                                                      o.max_surface_slant, o.support_neighbours);
  const Triangulation& tri = r.match.triangulation;
  r.camera_points = tri.points;
  r.cloud.points.reserve(tri.points.size());
  for (const Vec3& p : tri.points) r.cloud.points.push_back(in.left_camera * p);
  r.cloud.viewpoint = in.left_camera;
  r.timings.triangulation = r.match.timings.triangulation + seconds_since(t0);

  StereoCloudCounts& c = r.counts;
  c.features_left = r.match.keypoints_left.size();
  c.features_right = r.match.keypoints_right.size();
  c.left_with_candidates = r.match.left_with_candidates;
  c.rejected_scale_pairs = r.match.rejected_scale_pairs;
  c.rejected_scale = r.match.rejected_scale;
  c.rejected_ratio = r.match.rejected_ratio;
  c.rejected_chance = r.match.rejected_chance;
  c.rejected_left_right = r.match.rejected_left_right;
  c.matches = r.match.matches.size();
  c.rejected_depth = tri.rejected_depth;
  c.rejected_reprojection = tri.rejected_reprojection;
  c.points = tri.points.size();
  r.timings.total = seconds_since(start);
  return r;
}

StereoCloudResult stereo_cloud(const io::Scene& scene, const StereoCloudOptions& options) {
  validate_stereo_cloud_options(options);
  return stereo_cloud(load_stereo_input(scene), options);
}

std::vector<std::string> write_stereo_debug_images(const std::string& dir, const StereoInput& in,
                                                   const StereoCloudResult& r) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "is not a directory");
  auto path = [&](const char* name) { return (fs::path(dir) / name).string(); };
  std::vector<std::string> written;
  const cv::Mat l = bgr_of(in.left), rr = bgr_of(in.right);
  write_bgr(path("left.png"), l, written);
  write_bgr(path("right.png"), rr, written);
  write_bgr(path("left_undistorted.png"), undistorted(l, in.calibration.M1, in.calibration.D1),
            written);
  write_bgr(path("right_undistorted.png"), undistorted(rr, in.calibration.M2, in.calibration.D2),
            written);
  if (r.left_segmentation && r.right_segmentation) {
    write_bgr(path("left_mask.png"), masked(l, *r.left_segmentation), written);
    write_bgr(path("right_mask.png"), masked(rr, *r.right_segmentation), written);
  }
  write_bgr(path("left_features.png"), with_features(l, r.match.keypoints_left), written);
  write_bgr(path("right_features.png"), with_features(rr, r.match.keypoints_right), written);

  cv::Mat pair;
  cv::hconcat(l, rr, pair);
  std::vector<bool> kept(r.match.matches.size(), false);
  for (std::size_t k : r.match.triangulation.index) kept[k] = true;
  for (std::size_t i = 0; i < r.match.matches.size(); ++i) {
    const StereoMatch& m = r.match.matches[i];
    const cv::Point2d a(m.left.x(), m.left.y()), b(m.right.x() + l.cols, m.right.y());
    cv::line(pair, a, b, kept[i] ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
  }
  write_bgr(path("matches.png"), pair, written);
  return written;
}

}  // namespace ugrasp::vision
