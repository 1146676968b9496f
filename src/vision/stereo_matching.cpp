// Features (OpenCV features2d), epipolar matching with the calibration, triangulation.
#include "ugrasp/vision/stereo_matching.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "cv_bridge.hpp"
#include "ugrasp/core/error.hpp"

namespace ugrasp::vision {
namespace {

constexpr int kOrbDefaultFeatures = 5000;
// Pixels kept around the mask's and ROI's bounding box for detection (header comment).
constexpr int kDetectionMargin = 32;
// Feature pairs sampled for the a-contrario threshold: its 5 % quantile to about +-0.15 %.
constexpr std::size_t kChancePairs = 20000;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
};

cv::Ptr<cv::Feature2D> make_detector(const StereoMatchOptions& o) {
  switch (o.features) {
    case FeatureType::kSift:
      return cv::SIFT::create(o.max_features);
    case FeatureType::kOrb:
      return cv::ORB::create(o.max_features > 0 ? o.max_features : kOrbDefaultFeatures);
    case FeatureType::kAkaze:
      return cv::AKAZE::create();
  }
  return cv::SIFT::create();
}

cv::Mat feature_mask(const StereoView& v, const std::string& side) {
  const bool has_mask = !v.mask.empty();
  if (!has_mask && !v.roi) return {};
  cv::Mat mask;
  if (has_mask) {
    detail::check_view(v.mask, side + " mask");
    if (v.mask.width != v.image.width || v.mask.height != v.image.height)
      throw InputError(side + " mask", "is " + std::to_string(v.mask.width) + "x" +
                                           std::to_string(v.mask.height) + ", the image " +
                                           std::to_string(v.image.width) + "x" +
                                           std::to_string(v.image.height));
    mask = detail::to_mat(v.mask).clone();
  } else {
    mask = cv::Mat(v.image.height, v.image.width, CV_8UC1, cv::Scalar(255));
  }
  if (v.roi) {
    const PixelRect& r = *v.roi;
    if (!r.inside(v.image.width, v.image.height))
      throw InputError(side + " roi", "the rectangle (" + std::to_string(r.x) + ", " +
                                          std::to_string(r.y) + ", " + std::to_string(r.width) +
                                          "x" + std::to_string(r.height) +
                                          ") must be non-empty and inside the image");
    cv::Mat keep(mask.size(), CV_8UC1, cv::Scalar(0));
    keep(cv::Rect(r.x, r.y, r.width, r.height)).setTo(255);
    cv::bitwise_and(mask, keep, mask);
  }
  return mask;
}

Features detect(const StereoView& v, const StereoMatchOptions& o, const std::string& side) {
  Features f;
  const cv::Mat mask = feature_mask(v, side);
  const cv::Ptr<cv::Feature2D> det = make_detector(o);
  const cv::Mat image = detail::to_mat(v.image);
  if (mask.empty()) {
    det->detectAndCompute(image, mask, f.keypoints, f.descriptors);
  } else {
    const cv::Rect box = cv::boundingRect(mask);
    if (box.area() == 0) return f;  // nothing allowed
    const int x0 = std::max(0, box.x - kDetectionMargin);
    const int y0 = std::max(0, box.y - kDetectionMargin);
    const int x1 = std::min(image.cols, box.x + box.width + kDetectionMargin);
    const int y1 = std::min(image.rows, box.y + box.height + kDetectionMargin);
    const cv::Rect crop(x0, y0, x1 - x0, y1 - y0);
    det->detectAndCompute(image(crop), mask(crop), f.keypoints, f.descriptors);
    for (cv::KeyPoint& k : f.keypoints) {
      k.pt.x += static_cast<float>(x0);
      k.pt.y += static_cast<float>(y0);
    }
  }
  if (o.features == FeatureType::kAkaze && o.max_features > 0 &&
      static_cast<int>(f.keypoints.size()) > o.max_features) {
    // AKAZE has no cap of its own: keep the strongest responses.
    std::vector<int> order(f.keypoints.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return f.keypoints[static_cast<std::size_t>(a)].response >
             f.keypoints[static_cast<std::size_t>(b)].response;
    });
    order.resize(static_cast<std::size_t>(o.max_features));
    Features kept;
    for (int i : order) {
      kept.keypoints.push_back(f.keypoints[static_cast<std::size_t>(i)]);
      kept.descriptors.push_back(f.descriptors.row(i));
    }
    f = std::move(kept);
  }
  return f;
}

std::vector<Vec2> positions(const std::vector<cv::KeyPoint>& k) {
  std::vector<Vec2> p(k.size());
  for (std::size_t i = 0; i < k.size(); ++i) p[i] = {k[i].pt.x, k[i].pt.y};
  return p;
}

void check_image(const GrayImageView& v, const StereoCalibration& c, const std::string& side) {
  detail::check_view(v, side + " image");
  if (v.width != c.image_width || v.height != c.image_height)
    throw InputError(side + " image", "is " + std::to_string(v.width) + "x" +
                                          std::to_string(v.height) + ", the calibration is for " +
                                          std::to_string(c.image_width) + "x" +
                                          std::to_string(c.image_height));
}

void check_options(const StereoMatchOptions& o) {
  if (!(o.epipolar_tolerance > 0) || !std::isfinite(o.epipolar_tolerance))
    throw InputError("epipolar_tolerance", "must be a positive number of pixels");
  if (!(o.ratio == 0 || (o.ratio > 0 && o.ratio <= 1)))
    throw InputError("ratio", "must be 0 (off) or in (0, 1]");
  if (o.max_features < 0) throw InputError("max_features", "must be >= 0");
  if (!(o.chance_quantile >= 0 && o.chance_quantile < 1))
    throw InputError("chance_quantile", "must be in [0, 1) (0: off)");
  if (!(o.max_scale_ratio == 0 || (o.max_scale_ratio >= 1 && std::isfinite(o.max_scale_ratio))))
    throw InputError("max_scale_ratio", "must be 0 (off) or a finite ratio >= 1");
}

}  // namespace

FeatureType parse_feature_type(const std::string& text, const std::string& where) {
  if (text == "sift") return FeatureType::kSift;
  if (text == "orb") return FeatureType::kOrb;
  if (text == "akaze") return FeatureType::kAkaze;
  throw InputError(where, "unknown feature type '" + text + "' (sift, orb or akaze)");
}

const char* feature_type_name(FeatureType type) {
  switch (type) {
    case FeatureType::kSift:
      return "sift";
    case FeatureType::kOrb:
      return "orb";
    case FeatureType::kAkaze:
      return "akaze";
  }
  return "?";
}

StereoMatchResult match_stereo(const StereoView& left, const StereoView& right,
                               const StereoCalibration& c, const StereoMatchOptions& o) {
  check_options(o);
  check_image(left.image, c, "left");
  check_image(right.image, c, "right");
  validate_stereo_calibration(c, "calibration");

  StereoMatchResult res;
  auto t0 = std::chrono::steady_clock::now();
  const Features fl = detect(left, o, "left"), fr = detect(right, o, "right");
  res.timings.features = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  res.keypoints_left = positions(fl.keypoints);
  res.keypoints_right = positions(fr.keypoints);
  const std::size_t nl = res.keypoints_left.size(), nr = res.keypoints_right.size();
  if (nl == 0 || nr == 0) return res;

  const std::vector<Vec2> ul = undistort_pixels(c, Camera::kLeft, res.keypoints_left);
  const std::vector<Vec2> ur = undistort_pixels(c, Camera::kRight, res.keypoints_right);
  const Mat3 F = fundamental_matrix(c);
  const int norm = o.features == FeatureType::kSift ? cv::NORM_L2 : cv::NORM_HAMMING;

  // The a-contrario threshold: the chance_quantile quantile of the descriptor distances of
  // (nearly all unrelated) left x right pairs, on an even sample of at most kChancePairs.
  if (o.chance_quantile > 0) {
    const std::size_t pairs = nl * nr;
    const std::size_t step = std::max<std::size_t>(1, pairs / kChancePairs);
    std::vector<double> chance;
    chance.reserve(pairs / step + 1);
    for (std::size_t k = 0; k < pairs; k += step)
      chance.push_back(cv::norm(fl.descriptors.row(static_cast<int>(k / nr)),
                                fr.descriptors.row(static_cast<int>(k % nr)), norm));
    const auto at = chance.begin() + static_cast<std::ptrdiff_t>(
                                         o.chance_quantile * static_cast<double>(chance.size()));
    std::nth_element(chance.begin(), at, chance.end());
    res.chance_distance = *at;
  }

  // Candidate relation: (i, j) with j within the tolerance of i's epipolar line.
  struct Best {
    std::size_t j = 0;
    double d = std::numeric_limits<double>::infinity(), second = d, epi = 0;
  };
  std::vector<Best> best_for_left(nl);
  std::vector<Best> best_for_right(nr);  // best left feature per right feature (left-right check)
  std::vector<bool> has_candidate(nl, false);
  std::vector<bool> on_band(nl, false);  // a right feature on the line, before the scale test
  for (std::size_t i = 0; i < nl; ++i) {
    const Vec3 line = F * ul[i].homogeneous();
    const double ln = line.head<2>().norm();
    if (!(ln > 0)) continue;
    const cv::Mat di = fl.descriptors.row(static_cast<int>(i));
    for (std::size_t j = 0; j < nr; ++j) {
      const double epi = std::abs(line.dot(ur[j].homogeneous())) / ln;
      if (!(epi <= o.epipolar_tolerance)) continue;
      on_band[i] = true;
      if (o.max_scale_ratio > 0) {  // one surface patch: nearly one image scale in both eyes
        const double sl = fl.keypoints[i].size, sr = fr.keypoints[j].size;
        if (!(std::max(sl, sr) <= o.max_scale_ratio * std::min(sl, sr))) {
          ++res.rejected_scale_pairs;
          continue;
        }
      }
      has_candidate[i] = true;
      const double d = cv::norm(di, fr.descriptors.row(static_cast<int>(j)), norm);
      Best& b = best_for_left[i];
      if (d < b.d) {
        b.second = b.d;
        b.d = d;
        b.j = j;
        b.epi = epi;
      } else if (d < b.second) {
        b.second = d;
      }
      Best& r = best_for_right[j];
      if (d < r.d) {
        r.d = d;
        r.j = i;
      }
    }
  }

  std::vector<Vec2> ml, mr;
  for (std::size_t i = 0; i < nl; ++i) {
    if (on_band[i] && !has_candidate[i]) ++res.rejected_scale;
    if (!has_candidate[i]) continue;
    ++res.left_with_candidates;
    const Best& b = best_for_left[i];
    if (o.ratio > 0 && std::isfinite(b.second) && !(b.d < o.ratio * b.second)) {
      ++res.rejected_ratio;
      continue;
    }
    if (o.chance_quantile > 0 && !(b.d < res.chance_distance)) {
      ++res.rejected_chance;
      continue;
    }
    if (o.left_right_check && best_for_right[b.j].j != i) {
      ++res.rejected_left_right;
      continue;
    }
    StereoMatch m;
    m.left = res.keypoints_left[i];
    m.right = res.keypoints_right[b.j];
    m.left_feature = i;
    m.right_feature = b.j;
    m.descriptor_distance = b.d;
    m.epipolar_distance = b.epi;
    res.matches.push_back(m);
    ml.push_back(ul[i]);
    mr.push_back(ur[b.j]);
  }
  res.timings.matching = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  res.triangulation = triangulate_undistorted(c, ml, mr, o.triangulation);
  res.timings.triangulation = seconds_since(t0);
  return res;
}

StereoMatchResult match_stereo(const std::string& left_path, const std::string& right_path,
                               const StereoCalibration& calibration,
                               const StereoMatchOptions& options) {
  const GrayImage l = read_gray_image(left_path), r = read_gray_image(right_path);
  StereoView lv, rv;
  lv.image = l.view();
  rv.image = r.view();
  try {
    return match_stereo(lv, rv, calibration, options);
  } catch (const InputError& e) {
    const std::string msg = e.what();
    if (msg.rfind("left image", 0) == 0) throw InputError(left_path, msg);
    if (msg.rfind("right image", 0) == 0) throw InputError(right_path, msg);
    throw;
  }
}

}  // namespace ugrasp::vision
