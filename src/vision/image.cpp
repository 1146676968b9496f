// Image files through OpenCV's imgcodecs.
#include "ugrasp/vision/image.hpp"

#include <cstring>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cv_bridge.hpp"
#include "ugrasp/core/error.hpp"

namespace ugrasp::vision {

namespace {

cv::Mat read_image(const std::string& path, int flags) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path, "cannot read the image: no such file");
  cv::Mat m;
  try {
    m = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    throw InputError(path, "cannot decode the image: " + e.err);
  }
  if (m.empty()) throw InputError(path, "cannot decode the image (not a format OpenCV reads)");
  if (m.depth() != CV_8U) m.convertTo(m, CV_8U);
  return m;
}

void write_png(const std::string& path, const cv::Mat& m) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, m);
  } catch (const cv::Exception& e) {
    throw InputError(path, "cannot write the PNG: " + e.err);
  }
  if (!ok) throw InputError(path, "cannot write the PNG");
}

}  // namespace

GrayImage read_gray_image(const std::string& path) {
  const cv::Mat m = read_image(path, cv::IMREAD_GRAYSCALE);
  GrayImage out;
  out.width = m.cols;
  out.height = m.rows;
  out.pixels.resize(static_cast<std::size_t>(m.cols) * static_cast<std::size_t>(m.rows));
  for (int y = 0; y < m.rows; ++y)
    std::memcpy(out.pixels.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(m.cols),
                m.ptr(y), static_cast<std::size_t>(m.cols));
  return out;
}

ColorImage read_color_image(const std::string& path) {
  const cv::Mat bgr = read_image(path, cv::IMREAD_COLOR);
  ColorImage out;
  out.width = bgr.cols;
  out.height = bgr.rows;
  out.pixels.resize(3 * static_cast<std::size_t>(bgr.cols) * static_cast<std::size_t>(bgr.rows));
  cv::Mat rgb = detail::to_mat(out);
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return out;
}

GrayImage to_gray(const ColorImage& image) {
  if (image.empty()) throw InputError("to_gray", "the image is empty");
  GrayImage out;
  out.width = image.width;
  out.height = image.height;
  out.pixels.resize(static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height));
  cv::Mat g(out.height, out.width, CV_8UC1, out.pixels.data());
  cv::cvtColor(detail::to_mat(image), g, cv::COLOR_RGB2GRAY);
  return out;
}

void write_gray_png(const std::string& path, const GrayImageView& image) {
  detail::check_view(image, path);
  write_png(path, detail::to_mat(image));
}

void write_color_png(const std::string& path, const ColorImage& image) {
  if (image.empty()) throw InputError(path, "the image is empty");
  cv::Mat bgr;
  cv::cvtColor(detail::to_mat(image), bgr, cv::COLOR_RGB2BGR);
  write_png(path, bgr);
}

}  // namespace ugrasp::vision
