// Grayscale 8-bit images as plain buffers, the only image type of the vision stage's API (OpenCV
// stays in src/vision). A GrayImageView borrows rows of `width` bytes, `stride` bytes apart; a
// GrayImage owns a tightly packed buffer.
//
// Thread-safety: value types; reading one image from several threads is safe. Lifetime: a view
// does not own its pixels, which must outlive every call it is passed to.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ugrasp::vision {

/// A borrowed 8-bit single-channel image: pixel (x, y) is data[y * stride + x].
struct GrayImageView {
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;  // bytes from one row to the next, >= width
  const std::uint8_t* data = nullptr;

  bool empty() const { return data == nullptr || width <= 0 || height <= 0; }
};

/// An owned, tightly packed 8-bit single-channel image (stride == width).
struct GrayImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;

  GrayImageView view() const { return {width, height, width, pixels.data()}; }
};

/// Reads any format OpenCV's imread decodes (PNG, JPEG, PGM, ...) and converts it to 8-bit gray.
/// Throws InputError(path, ...) when the file is missing or not a decodable image.
GrayImage read_gray_image(const std::string& path);

/// Writes `image` as PNG (8-bit gray). Throws InputError(path, ...) when it cannot be written.
void write_gray_png(const std::string& path, const GrayImageView& image);

}  // namespace ugrasp::vision
