// Internal: the vision stage's plain types <-> OpenCV (never included by a public header).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "ugrasp/core/error.hpp"
#include "ugrasp/vision/image.hpp"

namespace ugrasp::vision::detail {

/// A cv::Mat header over the view's pixels (no copy; read-only use only).
inline cv::Mat to_mat(const GrayImageView& v) {
  return cv::Mat(v.height, v.width, CV_8UC1, const_cast<std::uint8_t*>(v.data),
                 static_cast<std::size_t>(v.stride));
}

/// A cv::Mat header (CV_8UC3, R G B order) over the image's pixels (no copy). The cast is for
/// OpenCV's constructor only: write through it only when `image` is yours to modify.
inline cv::Mat to_mat(const ColorImage& image) {
  return cv::Mat(image.height, image.width, CV_8UC3,
                 const_cast<std::uint8_t*>(image.pixels.data()));
}

/// Throws InputError(where, ...) for an empty view or one whose stride is below its width.
inline void check_view(const GrayImageView& v, const std::string& where) {
  if (v.empty()) throw InputError(where, "the image is empty");
  if (v.stride < v.width)
    throw InputError(where, "stride " + std::to_string(v.stride) + " is below the width " +
                                std::to_string(v.width));
}

template <typename Derived>
cv::Mat to_cv(const Eigen::MatrixBase<Derived>& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int r = 0; r < out.rows; ++r)
    for (int c = 0; c < out.cols; ++c) out.at<double>(r, c) = m(r, c);
  return out;
}

inline std::vector<cv::Point2d> to_cv(const std::vector<Eigen::Vector2d>& p) {
  std::vector<cv::Point2d> out(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) out[i] = {p[i].x(), p[i].y()};
  return out;
}

}  // namespace ugrasp::vision::detail
