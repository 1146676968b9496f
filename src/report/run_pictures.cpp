// Pictures of a run (include/ugrasp/report/run_pictures.hpp).
#include "ugrasp/report/run_pictures.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <variant>

#include "ugrasp/core/error.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/grasp/hand_geometry.hpp"
#include "ugrasp/io/output_file.hpp"

namespace ugrasp::report {
namespace {

// Projects world points into the image; `visible[i]` is false for points behind the camera.
struct Projector {
  cv::Mat K, D, rvec, tvec;
  Pose world_to_camera;

  explicit Projector(const PictureCamera& c) : world_to_camera(c.camera_in_world.inverse()) {
    K = cv::Mat(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) K.at<double>(r, k) = c.intrinsics(r, k);
    D = cv::Mat(1, int(c.distortion.size()), CV_64F);
    for (std::size_t i = 0; i < c.distortion.size(); ++i) D.at<double>(0, int(i)) = c.distortion[i];
    rvec = cv::Mat::zeros(3, 1, CV_64F);  // points are moved into the camera frame first
    tvec = cv::Mat::zeros(3, 1, CV_64F);
  }

  std::vector<cv::Point2d> project(const std::vector<Vec3>& world,
                                   std::vector<bool>& visible) const {
    std::vector<cv::Point3d> cam;
    visible.assign(world.size(), false);
    std::vector<int> index;
    for (std::size_t i = 0; i < world.size(); ++i) {
      const Vec3 p = world_to_camera * world[i];
      if (p.z() > 1e-3) {
        cam.emplace_back(p.x(), p.y(), p.z());
        index.push_back(int(i));
        visible[i] = true;
      }
    }
    std::vector<cv::Point2d> px_visible, out(world.size());
    if (!cam.empty()) cv::projectPoints(cam, rvec, tvec, K, D, px_visible);
    for (std::size_t k = 0; k < index.size(); ++k) out[std::size_t(index[k])] = px_visible[k];
    return out;
  }
  bool point(const Vec3& world, cv::Point& px) const {
    std::vector<bool> vis;
    const auto p = project({world}, vis);
    if (!vis[0] || !std::isfinite(p[0].x) || !std::isfinite(p[0].y)) return false;
    px = cv::Point(int(std::lround(p[0].x)), int(std::lround(p[0].y)));
    return true;
  }
};

// Red (low) to blue (high), BGR, t in [0, 1].
cv::Scalar likelihood_colour(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return cv::Scalar(255.0 * t, 40.0, 255.0 * (1.0 - t));
}

void draw_outline(cv::Mat& img, const Projector& cam, const AnyShape& shape, const Pose& pose,
                  int samples, const cv::Scalar& colour) {
  Rng rng(7);
  std::vector<Vec3> pts;
  pts.reserve(std::size_t(samples));
  for (int i = 0; i < samples; ++i)
    pts.push_back(pose *
                  std::visit([&](const auto& s) { return s.sample_surface(rng).point; }, shape));
  std::vector<bool> vis;
  const auto px = cam.project(pts, vis);
  for (std::size_t i = 0; i < px.size(); ++i)
    if (vis[i]) cv::circle(img, px[i], 1, colour, cv::FILLED, cv::LINE_AA);
}

void draw_segment(cv::Mat& img, const Projector& cam, const Vec3& a, const Vec3& b, double radius,
                  const cv::Scalar& colour) {
  cv::Point pa, pb;
  if (!cam.point(a, pa) || !cam.point(b, pb)) return;
  // Line width ~ the capsule's apparent diameter at its middle.
  const Vec3 mid = cam.world_to_camera * (0.5 * (a + b));
  const double f = 0.5 * (cam.K.at<double>(0, 0) + cam.K.at<double>(1, 1));
  const int width = std::clamp(int(std::lround(2.0 * radius * f / mid.z())), 1, 40);
  cv::line(img, pa, pb, colour, width, cv::LINE_AA);
}

void draw_box_edges(cv::Mat& img, const Projector& cam, const Pose& pose, const Vec3& size,
                    const cv::Scalar& colour, int width) {
  const Vec3 h = 0.5 * size;
  std::vector<Vec3> corners;
  for (int i = 0; i < 8; ++i)
    corners.push_back(
        pose * Vec3((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(), (i & 4 ? 1 : -1) * h.z()));
  for (int i = 0; i < 8; ++i)
    for (int bit : {1, 2, 4})
      if (!(i & bit)) {
        cv::Point pa, pb;
        if (cam.point(corners[std::size_t(i)], pa) && cam.point(corners[std::size_t(i | bit)], pb))
          cv::line(img, pa, pb, colour, width, cv::LINE_AA);
      }
}

// The hand in its open posture, blended at 60 % so the object stays visible under the fingers.
void draw_hand(cv::Mat& img, const Projector& cam, const robot::Hand& hand, const PictureGrasp& g,
               const cv::Scalar& colour) {
  const robot::JointVector open = hand.posture(hand.grasp() ? hand.grasp()->open : "open");
  cv::Mat layer = img.clone();
  for (const grasp::Body& b : grasp::posed_hand(hand, g.palm, open)) {
    if (const auto* c = std::get_if<grasp::WorldCapsule>(&b.geometry))
      draw_segment(layer, cam, c->a, c->b, c->radius, colour);
    else if (const auto* x = std::get_if<grasp::WorldBox>(&b.geometry))
      draw_box_edges(layer, cam, x->pose, x->size, colour, 2);
  }
  cv::addWeighted(layer, 0.6, img, 0.4, 0.0, img);
  // The approach: an arrow 6 cm long ending at the palm.
  cv::Point from, to;
  if (cam.point(g.palm.translation - 0.06 * g.approach, from) && cam.point(g.palm.translation, to))
    cv::arrowedLine(img, from, to, cv::Scalar(0, 255, 255), 2, cv::LINE_AA, 0, 0.25);
}

void caption(cv::Mat& img, const std::string& text) {
  cv::putText(img, text, cv::Point(8, 22), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 3,
              cv::LINE_AA);
  cv::putText(img, text, cv::Point(8, 22), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255),
              1, cv::LINE_AA);
}

void write_png(const cv::Mat& img, const std::string& path) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", img, bytes)) throw InputError(path, "cannot encode the PNG");
  io::write_file_atomically(path, std::string(bytes.begin(), bytes.end()));
}

std::string score_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", s);
  return buf;
}

}  // namespace

std::vector<std::string> draw_run_pictures(const RunPictureInput& in, const std::string& dir,
                                           const RunPictureOptions& options) {
  const cv::Mat image = cv::imread(in.left_image, cv::IMREAD_COLOR);
  if (image.empty()) throw InputError(in.left_image, "cannot read the image");
  const Projector cam(in.camera);
  std::vector<std::string> written;
  const std::filesystem::path out(dir);

  // 1. Particles (Fig. 13c/19): the object's origin at each heavy particle, red -> blue by
  //    log-likelihood, the best particle's outline, and the measured points.
  cv::Mat particles = image.clone();
  const std::size_t n = std::min(in.particles.size(), std::size_t(options.max_particles));
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < n; ++i)
    if (std::isfinite(in.particles[i].log_likelihood)) {
      lo = std::min(lo, in.particles[i].log_likelihood);
      hi = std::max(hi, in.particles[i].log_likelihood);
    }
  if (in.object && n > 0)
    draw_outline(particles, cam, *in.object, in.particles[0].pose, options.outline_samples,
                 cv::Scalar(80, 220, 80));
  std::vector<Vec3> centres;
  for (std::size_t i = 0; i < n; ++i) centres.push_back(in.particles[i].pose.translation);
  std::vector<bool> vis;
  const auto px = cam.project(centres, vis);
  for (std::size_t i = n; i-- > 0;) {  // lightest first, so the heaviest end up on top
    if (!vis[i]) continue;
    const double ll = in.particles[i].log_likelihood;
    const double t = hi > lo && std::isfinite(ll) ? (ll - lo) / (hi - lo) : 1.0;
    cv::circle(particles, px[i], 2, likelihood_colour(t), cv::FILLED, cv::LINE_AA);
  }
  const auto cloud_px = cam.project(in.cloud, vis);
  for (std::size_t i = 0; i < cloud_px.size(); ++i)
    if (vis[i])
      cv::drawMarker(particles, cloud_px[i], cv::Scalar(0, 255, 255), cv::MARKER_CROSS, 7);
  caption(particles, std::to_string(n) + " heaviest particles (red low -> blue high likelihood)");
  write_png(particles, (out / "particles.png").string());
  written.push_back("particles.png");

  if (in.grasps.empty() || !in.hand) return written;

  // 2. The chosen grasp, drawn in the open posture at its palm pose.
  cv::Mat chosen = image.clone();
  if (in.object && !in.particles.empty())
    draw_outline(chosen, cam, *in.object, in.particles[0].pose, options.outline_samples,
                 cv::Scalar(80, 220, 80));
  draw_hand(chosen, cam, *in.hand, in.grasps[0], cv::Scalar(255, 160, 0));
  caption(chosen, "chosen grasp, score " + score_text(in.grasps[0].score));
  write_png(chosen, (out / "grasp.png").string());
  written.push_back("grasp.png");

  // 3. The top grasps side by side, each cropped about the object.
  cv::Point centre(image.cols / 2, image.rows / 2);
  if (!in.particles.empty()) cam.point(in.particles[0].pose.translation, centre);
  const int half = std::min({160, image.cols / 2, image.rows / 2});
  const cv::Rect crop(std::clamp(centre.x - half, 0, image.cols - 2 * half),
                      std::clamp(centre.y - half, 0, image.rows - 2 * half), 2 * half, 2 * half);
  std::vector<cv::Mat> tiles;
  const int k = std::min(int(in.grasps.size()), options.top_grasps);
  for (int i = 0; i < k; ++i) {
    cv::Mat tile = image.clone();
    if (in.object && !in.particles.empty())
      draw_outline(tile, cam, *in.object, in.particles[0].pose, options.outline_samples / 2,
                   cv::Scalar(80, 220, 80));
    draw_hand(tile, cam, *in.hand, in.grasps[std::size_t(i)], cv::Scalar(255, 160, 0));
    tile = tile(crop).clone();
    // (Built by appending: GCC 12 warns falsely (-Wrestrict) on chained string operator+.)
    std::string label = "#";
    label.append(std::to_string(i + 1))
        .append("  ")
        .append(score_text(in.grasps[std::size_t(i)].score));
    caption(tile, label);
    tiles.push_back(tile);
  }
  cv::Mat row;
  cv::hconcat(tiles, row);
  write_png(row, (out / "top_grasps.png").string());
  written.push_back("top_grasps.png");
  return written;
}

}  // namespace ugrasp::report
