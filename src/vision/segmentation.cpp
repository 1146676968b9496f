// GrabCut segmentation with removal of the components touching the rectangle's contour, and the
// transfer of the left rectangle to the right image.
#include "ugrasp/vision/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "cv_bridge.hpp"
#include "ugrasp/core/error.hpp"

namespace ugrasp::vision {
namespace {

std::string rect_text(const PixelRect& r) {
  return "(" + std::to_string(r.x) + ", " + std::to_string(r.y) + ", " + std::to_string(r.width) +
         "x" + std::to_string(r.height) + ")";
}

// Samples per rectangle edge for transfer_roi (corners included).
constexpr int kEdgeSamples = 9;

// GrabCut seeds its colour models with k-means++, which draws from the calling thread's
// cv::theRNG(): a fixed seed for the call makes a mask depend on the image alone (not on what ran
// before in the thread), and the caller's generator is restored afterwards.
class SeededRng {
 public:
  SeededRng() : saved_(cv::theRNG()) { cv::theRNG() = cv::RNG(0x5eedu); }
  ~SeededRng() { cv::theRNG() = saved_; }
  SeededRng(const SeededRng&) = delete;
  SeededRng& operator=(const SeededRng&) = delete;

 private:
  cv::RNG saved_;
};

// GrabCut again at full resolution on the kept mask's bounding box (padded), initialised from
// the mask: `refine_band` px either side of its boundary are "probably" foreground/background
// (as the coarse labels say), the mask's core is foreground, the rest of the box background. Only
// the band can change, so the contour rule's decision stands; the graph has the box's pixels only.
void refine_boundary(const cv::Mat& bgr, const cv::Rect& rect, const SegmentationOptions& o,
                     cv::Mat& fg) {
  const int r = o.refine_band;
  const int pad = 2 * r + 4;  // background samples all round the band
  cv::Rect box = cv::boundingRect(fg);
  box = cv::Rect(box.x - pad, box.y - pad, box.width + 2 * pad, box.height + 2 * pad) &
        cv::Rect(0, 0, bgr.cols, bgr.rows);
  const cv::Mat kernel =
      cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
  cv::Mat core, reach;
  cv::erode(fg(box), core, kernel);
  cv::dilate(fg(box), reach, kernel);
  cv::Mat labels(box.size(), CV_8UC1, cv::Scalar(cv::GC_BGD));
  labels.setTo(cv::GC_PR_BGD, reach);
  labels.setTo(cv::GC_PR_FGD, fg(box));
  labels.setTo(cv::GC_FGD, core);
  // Only the rectangle may be foreground.
  cv::Mat outside(labels.size(), CV_8UC1, cv::Scalar(255));
  outside((rect - box.tl()) & cv::Rect(0, 0, box.width, box.height)).setTo(0);
  labels.setTo(cv::GC_BGD, outside);
  cv::Mat bgd_model, fgd_model;
  cv::grabCut(bgr(box), labels, cv::Rect(), bgd_model, fgd_model, o.refine_iterations,
              cv::GC_INIT_WITH_MASK);
  fg(box).setTo(0);
  fg(box).setTo(255, (labels == cv::GC_FGD) | (labels == cv::GC_PR_FGD));
}

}  // namespace

void validate_segmentation_options(const SegmentationOptions& o) {
  if (o.iterations < 1) throw InputError("iterations", "must be >= 1");
  if (o.context_margin < -1) throw InputError("context_margin", "must be >= 0, or -1");
  if (o.contour_band < 1) throw InputError("contour_band", "must be >= 1");
  if (o.downscale < 1 || o.downscale > 8) throw InputError("downscale", "must be in [1, 8]");
  if (o.refine_band < 0) throw InputError("refine_band", "must be >= 0");
  if (o.refine_iterations < 1) throw InputError("refine_iterations", "must be >= 1");
}

Segmentation segment_object(const ColorImage& image, const PixelRect& roi,
                            const SegmentationOptions& o) {
  validate_segmentation_options(o);
  if (image.empty()) throw InputError("image", "the image is empty");
  if (!roi.inside(image.width, image.height))
    throw InputError("roi", "the rectangle " + rect_text(roi) +
                                " must be non-empty and inside the " + std::to_string(image.width) +
                                "x" + std::to_string(image.height) + " image");
  const SeededRng seeded;
  Segmentation s;
  s.roi = roi;
  s.mask.width = image.width;
  s.mask.height = image.height;
  s.mask.pixels.assign(
      static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height), 0);

  // The crop GrabCut sees, and the rectangle in its coordinates.
  cv::Rect crop(0, 0, image.width, image.height);
  if (o.context_margin >= 0) {
    const int x0 = std::max(0, roi.x - o.context_margin);
    const int y0 = std::max(0, roi.y - o.context_margin);
    const int x1 = std::min(image.width, roi.x + roi.width + o.context_margin);
    const int y1 = std::min(image.height, roi.y + roi.height + o.context_margin);
    crop = cv::Rect(x0, y0, x1 - x0, y1 - y0);
  }
  const cv::Rect rect(roi.x - crop.x, roi.y - crop.y, roi.width, roi.height);
  cv::Mat bgr;
  cv::cvtColor(detail::to_mat(image)(crop), bgr, cv::COLOR_RGB2BGR);

  cv::Mat labels(bgr.size(), CV_8UC1, cv::Scalar(cv::GC_BGD));
  if (rect.width == bgr.cols && rect.height == bgr.rows) {
    // The rectangle is the whole crop: GrabCut would have no background sample. Nothing can be
    // told apart from the table; everything touches the contour.
    return s;
  }
  cv::Mat bgd_model, fgd_model;
  if (o.downscale == 1) {
    cv::grabCut(bgr, labels, rect, bgd_model, fgd_model, o.iterations, cv::GC_INIT_WITH_RECT);
  } else {
    const double f = 1.0 / o.downscale;
    cv::Mat small;
    cv::resize(bgr, small, cv::Size(), f, f, cv::INTER_AREA);
    const int sx0 = rect.x / o.downscale, sy0 = rect.y / o.downscale;
    const int sx1 = std::min(small.cols, (rect.x + rect.width + o.downscale - 1) / o.downscale);
    const int sy1 = std::min(small.rows, (rect.y + rect.height + o.downscale - 1) / o.downscale);
    const cv::Rect srect(sx0, sy0, std::max(1, sx1 - sx0), std::max(1, sy1 - sy0));
    cv::Mat small_labels(small.size(), CV_8UC1, cv::Scalar(cv::GC_BGD));
    if (srect.width < small.cols || srect.height < small.rows)
      cv::grabCut(small, small_labels, srect, bgd_model, fgd_model, o.iterations,
                  cv::GC_INIT_WITH_RECT);
    cv::resize(small_labels, labels, bgr.size(), 0, 0, cv::INTER_NEAREST);
    // Only the rectangle may be foreground.
    cv::Mat outside(labels.size(), CV_8UC1, cv::Scalar(255));
    outside(rect).setTo(0);
    labels.setTo(cv::GC_BGD, outside);
  }
  cv::Mat fg = (labels == cv::GC_FGD) | (labels == cv::GC_PR_FGD);  // 255 / 0
  s.grabcut_pixels = static_cast<std::size_t>(cv::countNonZero(fg));

  if (o.drop_border_components && s.grabcut_pixels > 0) {
    cv::Mat comp, stats, centroids;
    const int n = cv::connectedComponentsWithStats(fg, comp, stats, centroids, 8, CV_32S);
    std::vector<bool> drop(static_cast<std::size_t>(n), false);
    const int band = o.contour_band - 1;
    const int rx0 = rect.x + band, ry0 = rect.y + band;
    const int rx1 = rect.x + rect.width - 1 - band, ry1 = rect.y + rect.height - 1 - band;
    for (int k = 1; k < n; ++k) {
      const int l = stats.at<int>(k, cv::CC_STAT_LEFT), t = stats.at<int>(k, cv::CC_STAT_TOP);
      const int r = l + stats.at<int>(k, cv::CC_STAT_WIDTH) - 1;
      const int b = t + stats.at<int>(k, cv::CC_STAT_HEIGHT) - 1;
      // Nothing outside the rectangle is foreground, so a component reaches the band exactly
      // when its bounding box does.
      drop[static_cast<std::size_t>(k)] = l <= rx0 || t <= ry0 || r >= rx1 || b >= ry1;
      if (drop[static_cast<std::size_t>(k)]) {
        ++s.components_dropped;
        s.dropped_pixels += static_cast<std::size_t>(stats.at<int>(k, cv::CC_STAT_AREA));
      } else {
        ++s.components_kept;
      }
    }
    for (int y = 0; y < fg.rows; ++y) {
      const int* c = comp.ptr<int>(y);
      std::uint8_t* f = fg.ptr<std::uint8_t>(y);
      for (int x = 0; x < fg.cols; ++x)
        if (f[x] && drop[static_cast<std::size_t>(c[x])]) f[x] = 0;
    }
  } else if (s.grabcut_pixels > 0) {
    cv::Mat comp;
    s.components_kept = cv::connectedComponents(fg, comp, 8, CV_32S) - 1;
  }
  if (o.refine_band > 0 && o.downscale > 1 && s.components_kept > 0) {
    refine_boundary(bgr, rect, o, fg);
    cv::Mat comp;
    s.components_kept = cv::connectedComponents(fg, comp, 8, CV_32S) - 1;
  }
  cv::Mat out(image.height, image.width, CV_8UC1, s.mask.pixels.data());
  fg.copyTo(out(crop));
  s.object_pixels = static_cast<std::size_t>(cv::countNonZero(out));
  return s;
}

PixelRect transfer_roi(const StereoCalibration& c, const PixelRect& left_roi, double min_depth,
                       double max_depth) {
  if (!(min_depth > 0) || !std::isfinite(min_depth))
    throw InputError("min_depth", "must be a positive, finite depth in metres");
  if (!(max_depth > min_depth) || !std::isfinite(max_depth))
    throw InputError("max_depth", "must be finite and above min_depth");
  if (!left_roi.inside(c.image_width, c.image_height))
    throw InputError(
        "roi", "the rectangle " + rect_text(left_roi) + " must be non-empty and inside the " +
                   std::to_string(c.image_width) + "x" + std::to_string(c.image_height) + " image");
  std::vector<Vec2> px;
  const double x0 = left_roi.x, y0 = left_roi.y;
  const double x1 = left_roi.x + left_roi.width - 1.0, y1 = left_roi.y + left_roi.height - 1.0;
  for (int i = 0; i < kEdgeSamples; ++i) {
    const double t = static_cast<double>(i) / (kEdgeSamples - 1);
    px.push_back({x0 + t * (x1 - x0), y0});
    px.push_back({x0 + t * (x1 - x0), y1});
    px.push_back({x0, y0 + t * (y1 - y0)});
    px.push_back({x1, y0 + t * (y1 - y0)});
  }
  const std::vector<Vec2> u = undistort_pixels(c, Camera::kLeft, px);
  const Mat3 Minv = c.M1.inverse();
  std::vector<cv::Point3d> pts;
  for (const Vec2& p : u) {
    const Vec3 ray = Minv * p.homogeneous();  // z = 1
    for (double z : {min_depth, max_depth}) {
      const Vec3 X = c.R * (ray * (z / ray.z())) + c.T;  // in the right camera frame
      if (X.z() > 0) pts.push_back({X.x(), X.y(), X.z()});
    }
  }
  if (pts.empty())
    throw InputError("roi", "no point of the rectangle is in front of the right camera");
  std::vector<cv::Point2d> proj;
  const cv::Mat zero = cv::Mat::zeros(3, 1, CV_64F);
  cv::Mat D(1, static_cast<int>(c.D2.size()), CV_64F);
  for (int i = 0; i < D.cols; ++i) D.at<double>(0, i) = c.D2(i);
  cv::projectPoints(pts, zero, zero, detail::to_cv(c.M2), D, proj);
  double lx = std::numeric_limits<double>::infinity(), ly = lx, hx = -lx, hy = -lx;
  for (const cv::Point2d& p : proj) {
    lx = std::min(lx, p.x);
    ly = std::min(ly, p.y);
    hx = std::max(hx, p.x);
    hy = std::max(hy, p.y);
  }
  // Clipped to the image inset by the left rectangle's smallest margin (at least 1 px), so the
  // right image keeps as much outside the rectangle for GrabCut's background model.
  const int m =
      std::max(1, std::min({left_roi.x, left_roi.y, c.image_width - left_roi.x - left_roi.width,
                            c.image_height - left_roi.y - left_roi.height}));
  const int ix0 = std::max(m, static_cast<int>(std::floor(lx)));
  const int iy0 = std::max(m, static_cast<int>(std::floor(ly)));
  const int ix1 = std::min(c.image_width - m, static_cast<int>(std::ceil(hx)) + 1);
  const int iy1 = std::min(c.image_height - m, static_cast<int>(std::ceil(hy)) + 1);
  if (ix1 - ix0 < 1 || iy1 - iy0 < 1)
    throw InputError("roi", "the rectangle " + rect_text(left_roi) +
                                " maps outside the right image at every depth in [" +
                                std::to_string(min_depth) + ", " + std::to_string(max_depth) +
                                "] m");
  return {ix0, iy0, ix1 - ix0, iy1 - iy0};
}

}  // namespace ugrasp::vision
