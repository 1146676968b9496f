// Grayscale image files through OpenCV's imgcodecs.
#include "ugrasp/vision/image.hpp"

#include <cstring>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cv_bridge.hpp"
#include "ugrasp/core/error.hpp"

namespace ugrasp::vision {

GrayImage read_gray_image(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path, "cannot read the image: no such file");
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    throw InputError(path, "cannot decode the image: " + e.err);
  }
  if (m.empty()) throw InputError(path, "cannot decode the image (not a format OpenCV reads)");
  if (m.depth() != CV_8U) m.convertTo(m, CV_8U);
  GrayImage out;
  out.width = m.cols;
  out.height = m.rows;
  out.pixels.resize(static_cast<std::size_t>(m.cols) * static_cast<std::size_t>(m.rows));
  for (int y = 0; y < m.rows; ++y)
    std::memcpy(out.pixels.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(m.cols),
                m.ptr(y), static_cast<std::size_t>(m.cols));
  return out;
}

void write_gray_png(const std::string& path, const GrayImageView& image) {
  detail::check_view(image, path);
  bool ok = false;
  try {
    ok = cv::imwrite(path, detail::to_mat(image));
  } catch (const cv::Exception& e) {
    throw InputError(path, "cannot write the PNG: " + e.err);
  }
  if (!ok) throw InputError(path, "cannot write the PNG");
}

}  // namespace ugrasp::vision
