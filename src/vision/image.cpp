// Image files through OpenCV's imgcodecs.
#include "ugrasp/vision/image.hpp"

#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cv_bridge.hpp"
#include "ugrasp/core/error.hpp"

namespace ugrasp::vision {

namespace {

// Big-endian and little-endian unsigned integers from a header.
std::int64_t big_endian(const unsigned char* p, int bytes) {
  std::int64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}
std::int64_t little_endian(const unsigned char* p, int bytes) {
  std::int64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

// JPEG: markers from offset 2 until a start-of-frame (SOF0-SOF15 except DHT C4, JPG C8, DAC CC),
// whose segment holds precision (1 byte), height and width (2 bytes each, big-endian).
std::optional<ImageSize> jpeg_size(std::ifstream& in) {
  in.seekg(2);
  for (int segments = 0; segments < 4096; ++segments) {
    int c = in.get();
    if (c != 0xFF) return std::nullopt;
    while (c == 0xFF) c = in.get();  // fill bytes
    if (c == EOF) return std::nullopt;
    if (c == 0x01 || (c >= 0xD0 && c <= 0xD8)) continue;  // markers without a segment
    unsigned char len[2];
    if (!in.read(reinterpret_cast<char*>(len), 2)) return std::nullopt;
    const std::int64_t length = big_endian(len, 2);
    if (length < 2) return std::nullopt;
    if (c >= 0xC0 && c <= 0xCF && c != 0xC4 && c != 0xC8 && c != 0xCC) {
      unsigned char sof[5];
      if (!in.read(reinterpret_cast<char*>(sof), 5)) return std::nullopt;
      return ImageSize{big_endian(sof + 3, 2), big_endian(sof + 1, 2)};
    }
    in.seekg(length - 2, std::ios::cur);
  }
  return std::nullopt;
}

// PNM: "P1".."P7" then width and height as text, with '#' comments between tokens.
std::optional<ImageSize> pnm_size(std::ifstream& in) {
  in.seekg(2);
  std::int64_t v[2] = {0, 0};
  for (std::int64_t& x : v) {
    int c = in.get();
    while (c == '#' || std::isspace(c)) {
      if (c == '#')
        while (c != '\n' && c != EOF) c = in.get();
      c = in.get();
    }
    if (!std::isdigit(c)) return std::nullopt;
    for (int digits = 0; std::isdigit(c) && digits < 12; ++digits, c = in.get())
      x = 10 * x + (c - '0');
  }
  return ImageSize{v[0], v[1]};
}

cv::Mat read_image(const std::string& path, int flags) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path, "cannot read the image: no such file");
  if (const auto size = image_header_size(path);
      size && (size->width > kMaxImagePixels || size->height > kMaxImagePixels ||
               size->width * size->height > kMaxImagePixels))
    throw InputError(path, "the image is " + std::to_string(size->width) + " x " +
                               std::to_string(size->height) + " pixels, more than the " +
                               std::to_string(kMaxImagePixels) + "-pixel limit");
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

std::optional<ImageSize> image_header_size(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the image");
  unsigned char h[26] = {};
  in.read(reinterpret_cast<char*>(h), sizeof h);
  const std::streamsize n = in.gcount();
  in.clear();
  static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (n >= 24 && std::memcmp(h, kPng, 8) == 0 && std::memcmp(h + 12, "IHDR", 4) == 0)
    return ImageSize{big_endian(h + 16, 4), big_endian(h + 20, 4)};
  if (n >= 3 && h[0] == 0xFF && h[1] == 0xD8 && h[2] == 0xFF) return jpeg_size(in);
  if (n >= 26 && h[0] == 'B' && h[1] == 'M') {
    std::int64_t height = little_endian(h + 22, 4);
    if (height >= (std::int64_t{1} << 31)) height = (std::int64_t{1} << 32) - height;  // top-down
    return ImageSize{little_endian(h + 18, 4), height};
  }
  if (n >= 3 && h[0] == 'P' && h[1] >= '1' && h[1] <= '6' && std::isspace(h[2]))
    return pnm_size(in);
  return std::nullopt;
}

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
