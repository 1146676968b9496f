// Image sizes from file headers (vision/image.hpp): they agree with what OpenCV decodes on real
// files of many encoders, and an absurd size is refused before anything is decoded.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "opencv_samples.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/vision/image.hpp"

namespace ugrasp::vision {
namespace {

std::string temp_file(const std::string& name, const std::string& bytes) {
  const auto dir = std::filesystem::temp_directory_path() / "ugrasp_test_image_header";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::string big_endian(std::uint32_t v, int bytes) {
  std::string s;
  for (int i = bytes - 1; i >= 0; --i) s += static_cast<char>((v >> (8 * i)) & 0xFF);
  return s;
}
std::string little_endian(std::uint32_t v, int bytes) {
  std::string s;
  for (int i = 0; i < bytes; ++i) s += static_cast<char>((v >> (8 * i)) & 0xFF);
  return s;
}

// The signature and IHDR of a PNG of the given size, and nothing after it.
std::string png_header(std::uint32_t w, std::uint32_t h) {
  return std::string("\x89PNG\r\n\x1a\n", 8) + big_endian(13, 4) + "IHDR" + big_endian(w, 4) +
         big_endian(h, 4) + std::string("\x08\x00\x00\x00\x00", 5) + big_endian(0, 4);
}

// SOI, an APP0 segment to skip, then SOF0 with the given size.
std::string jpeg_header(std::uint32_t w, std::uint32_t h) {
  return std::string("\xFF\xD8\xFF\xE0", 4) + big_endian(6, 2) + "JFIF" +
         std::string("\xFF\xC0", 2) + big_endian(11, 2) + std::string("\x08", 1) +
         big_endian(h, 2) + big_endian(w, 2) + std::string("\x01\x01\x11\x00", 4);
}

// A 7 x 5 8-bit gray image as binary PGM (with a comment) and as an 8-bit BMP (bottom-up,
// gray palette, rows padded to 4 bytes).
std::string pgm_7x5() {
  std::string s = "P5\n# made by the test\n7 5\n255\n";
  for (int i = 0; i < 35; ++i) s += static_cast<char>(7 * i);
  return s;
}
std::string bmp_7x5() {
  const int row = 8, palette = 256 * 4, offset = 14 + 40 + palette;
  std::string s =
      "BM" + little_endian(offset + row * 5, 4) + little_endian(0, 4) + little_endian(offset, 4);
  s += little_endian(40, 4) + little_endian(7, 4) + little_endian(5, 4) + little_endian(1, 2) +
       little_endian(8, 2) + little_endian(0, 4) + little_endian(row * 5, 4) +
       little_endian(2835, 4) + little_endian(2835, 4) + little_endian(256, 4) +
       little_endian(0, 4);
  for (int i = 0; i < 256; ++i) s += std::string(3, static_cast<char>(i)) + '\0';
  for (int y = 0; y < 5; ++y) s += std::string(7, static_cast<char>(30 * y)) + '\0';
  return s;
}

TEST(ImageHeader, SizesAgreeWithTheDecodedImagesOfRealFiles) {
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(test::kData)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".jpg" && ext != ".png") continue;
    const std::string path = entry.path().string();
    SCOPED_TRACE(path);
    const auto size = image_header_size(path);
    ASSERT_TRUE(size.has_value());
    GrayImage decoded;
    try {
      decoded = read_gray_image(path);
    } catch (const InputError&) {
      continue;  // a file OpenCV does not decode says nothing about its header
    }
    EXPECT_EQ(size->width, decoded.width);
    EXPECT_EQ(size->height, decoded.height);
    ++checked;
  }
  for (const auto& [name, bytes] : {std::pair{std::string("small.pgm"), pgm_7x5()},
                                    std::pair{std::string("small.bmp"), bmp_7x5()}}) {
    SCOPED_TRACE(name);
    const std::string path = temp_file(name, bytes);
    const auto size = image_header_size(path);
    ASSERT_TRUE(size.has_value());
    EXPECT_EQ(size->width, 7);
    EXPECT_EQ(size->height, 5);
    const GrayImage decoded = read_gray_image(path);
    EXPECT_EQ(decoded.width, 7);
    EXPECT_EQ(decoded.height, 5);
    ++checked;
  }
  std::printf("[ measured ] %d images: header size == decoded size\n", checked);
  EXPECT_GE(checked, 40);
}

TEST(ImageHeader, AbsurdSizesAreRefusedBeforeDecoding) {
  // Headers alone: nothing after them could be decoded, so a refusal names the size, not the
  // decoder.
  const auto refused = [](const std::string& path, const std::string& size_text) {
    for (int colour = 0; colour < 2; ++colour) {
      try {
        if (colour)
          read_color_image(path);
        else
          read_gray_image(path);
        ADD_FAILURE() << path << " was read";
      } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(path), std::string::npos) << what;
        EXPECT_NE(what.find(size_text), std::string::npos) << what;
        EXPECT_NE(what.find("limit"), std::string::npos) << what;
      }
    }
  };
  refused(temp_file("huge.png", png_header(20000, 20000)), "20000 x 20000");
  refused(temp_file("huge.jpg", jpeg_header(30000, 30000)), "30000 x 30000");
  refused(temp_file("wide.png", png_header(kMaxImagePixels + 1, 1)), "x 1 pixels");
  refused(temp_file("huge.pgm", "P5 100000 100000 255\n"), "100000 x 100000");
  // At the limit the size passes and the (missing) pixels fail to decode.
  const std::string at_limit = temp_file("limit.png", png_header(8192, 8192));
  EXPECT_EQ(image_header_size(at_limit)->width, 8192);
  try {
    read_gray_image(at_limit);
    ADD_FAILURE() << "decoded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot decode"), std::string::npos) << e.what();
  }
  // Unknown formats are left to the decoder.
  EXPECT_FALSE(image_header_size(temp_file("text.txt", "hello")).has_value());
}

}  // namespace
}  // namespace ugrasp::vision
