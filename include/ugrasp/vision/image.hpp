// 8-bit images as plain buffers, the only image types of the vision stage's API (OpenCV stays in
// src/vision): grayscale (GrayImageView borrows rows of `width` bytes, `stride` bytes apart;
// GrayImage owns a tightly packed buffer) and colour (ColorImage: interleaved R, G, B), and pixel
// rectangles.
//
// Thread-safety: value types; reading one image from several threads is safe. Lifetime: a view
// does not own its pixels, which must outlive every call it is passed to.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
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

/// An owned, tightly packed 8-bit colour image: pixel (x, y) is pixels[3 * (y * width + x) + c],
/// c = 0, 1, 2 for red, green, blue.
struct ColorImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;

  bool empty() const { return pixels.empty() || width <= 0 || height <= 0; }
};

/// Pixel rectangle [x, x + width) × [y, y + height).
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;

  /// Non-empty and inside a width × height image.
  bool inside(int image_width, int image_height) const {
    return width > 0 && height > 0 && x >= 0 && y >= 0 && x <= image_width - width &&
           y <= image_height - height;
  }
};

/// Largest image read_gray_image and read_color_image decode: 2^26 = 67.1 M pixels (an 8192 x 8192
/// image; the largest camera sensors have ~50 M): decoding takes 3 bytes per pixel and more in the
/// conversions, so an absurd size is refused from the header (docs/hardening.md "Huge inputs").
inline constexpr std::int64_t kMaxImagePixels = std::int64_t{1} << 26;

/// Width and height as the file's header states them, without decoding: PNG (IHDR), JPEG (the
/// first SOF marker), BMP and binary or text PNM (PGM, PPM, PBM). std::nullopt for other formats
/// or a header this cannot read (imread then decides). Throws InputError when the file cannot
/// be opened.
struct ImageSize {
  std::int64_t width = 0, height = 0;
};
std::optional<ImageSize> image_header_size(const std::string& path);

/// Reads any format OpenCV's imread decodes (PNG, JPEG, PGM, ...) and converts it to 8-bit gray.
/// Throws InputError(path, ...) when the file is missing or not a decodable image, or when its
/// header states more than kMaxImagePixels pixels (checked before anything is decoded).
GrayImage read_gray_image(const std::string& path);

/// Reads any format imread decodes as 8-bit colour (a gray file gives R = G = B). Throws
/// InputError(path, ...) like read_gray_image.
ColorImage read_color_image(const std::string& path);

/// The luminance image (OpenCV's cvtColor RGB2GRAY: 0.299 R + 0.587 G + 0.114 B, rounded; within
/// 1 of what read_gray_image gives for the same file).
GrayImage to_gray(const ColorImage& image);

/// Writes `image` as PNG (8-bit gray). Throws InputError(path, ...) when it cannot be written.
void write_gray_png(const std::string& path, const GrayImageView& image);

/// Writes `image` as PNG (8-bit colour). Throws InputError(path, ...) when it cannot be written.
void write_color_png(const std::string& path, const ColorImage& image);

}  // namespace ugrasp::vision
