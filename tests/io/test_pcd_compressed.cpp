// PCD DATA binary_compressed (PCL's usual binary form): two little-endian uint32 sizes, then LZF
// data holding the fields column-wise. The files are written here byte by byte from a known
// cloud with lzf_compress, and broken one way at a time (docs/io.md).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lzf.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "io/io_test_util.hpp"
#include "ugrasp/io/point_cloud.hpp"

namespace ugrasp::lzf_pcd_test {
namespace {

using test::input_error_of;
using ::testing::HasSubstr;

template <class T>
void append_raw(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));  // the test machines are little-endian, as PCD is
}

std::string lzf(const std::string& raw) {
  std::string out(raw.size() + raw.size() / 16 + 64, '\0');
  const unsigned n = lzf_compress(raw.data(), static_cast<unsigned>(raw.size()), out.data(),
                                  static_cast<unsigned>(out.size()));
  EXPECT_GT(n, 0u);
  out.resize(n);
  return out;
}

// The body: sizes then LZF data.
std::string compressed_body(const std::string& columns) {
  const std::string data = lzf(columns);
  std::string body;
  append_raw<std::uint32_t>(body, static_cast<std::uint32_t>(data.size()));
  append_raw<std::uint32_t>(body, static_cast<std::uint32_t>(columns.size()));
  return body + data;
}

std::string header(const std::string& fields, const std::string& sizes, const std::string& types,
                   const std::string& counts, std::size_t width, std::size_t height,
                   const std::string& data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " +
         sizes + "\nTYPE " + types + "\nCOUNT " + counts + "\nWIDTH " + std::to_string(width) +
         "\nHEIGHT " + std::to_string(height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         std::to_string(width * height) + "\nDATA " + data + "\n";
}

// A 20 x 10 grid on a plane with a constant colour: compressible, as real scans are.
std::vector<Vec3> known_points() {
  std::vector<Vec3> p;
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 20; ++c) p.emplace_back(0.01 * c - 0.1, 0.02 * r, 0.5 + 0.001 * c);
  return p;
}

// FIELDS x y z rgb normal_x (x y z float, rgb uint32, normal_x double): column-wise and
// record-wise bodies of the same cloud.
struct TwoForms {
  std::string compressed, binary;
};

TwoForms xyz_rgb_normal(const std::vector<Vec3>& pts) {
  std::string columns, records;
  for (int a = 0; a < 3; ++a)
    for (const Vec3& p : pts) append_raw<float>(columns, static_cast<float>(p[a]));
  for (std::size_t i = 0; i < pts.size(); ++i) append_raw<std::uint32_t>(columns, 0x00ff8040u);
  for (std::size_t i = 0; i < pts.size(); ++i) append_raw<double>(columns, 1.0);
  for (const Vec3& p : pts) {
    for (int a = 0; a < 3; ++a) append_raw<float>(records, static_cast<float>(p[a]));
    append_raw<std::uint32_t>(records, 0x00ff8040u);
    append_raw<double>(records, 1.0);
  }
  const auto head = [&](const char* data) {
    return header("x y z rgb normal_x", "4 4 4 4 8", "F F F U F", "1 1 1 1 1", 20, 10, data);
  };
  return {head("binary_compressed") + compressed_body(columns), head("binary") + records};
}

PointCloud parse(const std::string& text) {
  return io::parse_point_cloud(text, io::CloudFormat::kPcd, "scan.pcd");
}

TEST(PcdCompressed, ReadsTheSamePointsAsTheUncompressedFile) {
  const std::vector<Vec3> pts = known_points();
  const TwoForms files = xyz_rgb_normal(pts);
  // 200 points x 24 bytes: LZF really compressed (back-references, not only literals).
  EXPECT_LT(files.compressed.size(), files.binary.size() / 2);
  const PointCloud c = parse(files.compressed);
  const PointCloud b = parse(files.binary);
  ASSERT_EQ(c.size(), pts.size());
  ASSERT_EQ(b.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(c.points[i], b.points[i]) << i;
    for (int a = 0; a < 3; ++a)
      EXPECT_EQ(c.points[i][a], double(static_cast<float>(pts[i][a]))) << i << " " << a;
  }
  ASSERT_TRUE(c.viewpoint.has_value());
}

TEST(PcdCompressed, PaddingFieldsAreNotInTheCompressedData) {
  // PCL leaves the '_' fields out of the column blocks; x is F 8 here, y z F 4.
  const std::vector<Vec3> pts = known_points();
  std::string columns;
  for (const Vec3& p : pts) append_raw<double>(columns, p.x());
  for (const Vec3& p : pts) append_raw<float>(columns, static_cast<float>(p.y()));
  for (const Vec3& p : pts) append_raw<float>(columns, static_cast<float>(p.z()));
  const std::string text =
      header("x _ y z", "8 1 4 4", "F U F F", "1 4 1 1", 200, 1, "binary_compressed") +
      compressed_body(columns);
  const PointCloud c = parse(text);
  ASSERT_EQ(c.size(), pts.size());
  EXPECT_EQ(c.points[37].x(), pts[37].x());
  EXPECT_EQ(c.points[37].y(), double(static_cast<float>(pts[37].y())));
  EXPECT_EQ(c.points[199].z(), double(static_cast<float>(pts[199].z())));
}

TEST(PcdCompressed, OrganisedCloudSkipsAllNanPoints) {
  // A 4 x 3 depth image, pixels 1 and 6 without depth.
  std::string columns;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int a = 0; a < 3; ++a)
    for (int i = 0; i < 12; ++i)
      append_raw<float>(columns, i == 1 || i == 6 ? nan : 0.1f * float(i) + float(a));
  const PointCloud c = parse(header("x y z", "4 4 4", "F F F", "1 1 1", 4, 3, "binary_compressed") +
                             compressed_body(columns));
  EXPECT_EQ(c.size(), 10u);
  EXPECT_EQ(c.skipped_nan_points, 2u);
  EXPECT_FLOAT_EQ(float(c.points[1].x()), 0.2f);  // pixel 2
}

TEST(PcdCompressed, EmptyCloud) {
  std::string body;
  append_raw<std::uint32_t>(body, 0);
  append_raw<std::uint32_t>(body, 0);
  const PointCloud c =
      parse(header("x y z", "4 4 4", "F F F", "1 1 1", 0, 1, "binary_compressed") + body);
  EXPECT_EQ(c.size(), 0u);
}

TEST(PcdCompressed, TheReaderRoundTripsThroughAFile) {
  const test::ScratchDir dir("pcd_lzf");
  const TwoForms files = xyz_rgb_normal(known_points());
  test::write_bytes(dir.file("scan.pcd"), files.compressed);
  EXPECT_EQ(io::read_point_cloud(dir.file("scan.pcd")).size(), 200u);
}

// Bad input: each is an InputError naming the file and the field.
class PcdCompressedBad : public ::testing::Test {
 protected:
  void SetUp() override {
    const TwoForms files = xyz_rgb_normal(known_points());
    good_ = files.compressed;
    body_ = good_.find("DATA binary_compressed\n") + std::strlen("DATA binary_compressed\n");
  }
  void set_u32(std::string& text, std::size_t at, std::uint32_t v) {
    std::memcpy(text.data() + body_ + at, &v, 4);
  }
  std::uint32_t u32(std::size_t at) const {
    std::uint32_t v;
    std::memcpy(&v, good_.data() + body_ + at, 4);
    return v;
  }
  std::string good_;
  std::size_t body_ = 0;
};

TEST_F(PcdCompressedBad, BodyShorterThanTheTwoSizes) {
  EXPECT_THAT(input_error_of([&] { parse(good_.substr(0, body_ + 5)); }),
              HasSubstr("scan.pcd: truncated body: DATA binary_compressed: the body must start "
                        "with two 4-byte sizes (compressed, uncompressed) but has 5 bytes"));
}

TEST_F(PcdCompressedBad, UncompressedSizeDisagreesWithTheHeader) {
  std::string text = good_;
  set_u32(text, 4, u32(4) - 24);
  EXPECT_THAT(input_error_of([&] { parse(text); }),
              HasSubstr("scan.pcd: DATA binary_compressed: uncompressed size 4776 does not match "
                        "POINTS x bytes per point (200 x 24 = 4800)"));
}

TEST_F(PcdCompressedBad, TruncatedData) {
  const std::string text = good_.substr(0, good_.size() - 10);
  EXPECT_THAT(input_error_of([&] { parse(text); }),
              HasSubstr("scan.pcd: truncated body: DATA binary_compressed: compressed size " +
                        std::to_string(u32(0)) + " but the file has " +
                        std::to_string(u32(0) - 10) + " bytes after the sizes"));
}

TEST_F(PcdCompressedBad, CompressedSizeTooSmallLeavesBytesOver) {
  std::string text = good_;
  set_u32(text, 0, u32(0) - 3);
  EXPECT_THAT(input_error_of([&] { parse(text); }),
              HasSubstr("scan.pcd: 3 bytes after the " + std::to_string(u32(0) - 3) +
                        " bytes of compressed data (DATA binary_compressed: compressed size)"));
}

TEST_F(PcdCompressedBad, CorruptLzfData) {
  // A back-reference as the first instruction points before the start of the output.
  std::string text = good_;
  text[body_ + 8] = '\x20';
  EXPECT_THAT(input_error_of([&] { parse(text); }),
              HasSubstr("scan.pcd: DATA binary_compressed: the LZF data is corrupt: it does not "
                        "decompress to the 4800 bytes of the uncompressed size"));
}

TEST_F(PcdCompressedBad, DataThatDecompressesShort) {
  // Valid LZF of fewer bytes than the sizes promise (the first 100 bytes of the columns).
  const std::string head = good_.substr(0, body_);
  std::string body;
  std::string raw;
  for (int i = 0; i < 100; ++i) raw += static_cast<char>(i * 37);
  const std::string part = lzf(raw);
  append_raw<std::uint32_t>(body, static_cast<std::uint32_t>(part.size()));
  append_raw<std::uint32_t>(body, 4800);
  EXPECT_THAT(input_error_of([&] { parse(head + body + part); }),
              HasSubstr("scan.pcd: DATA binary_compressed: the LZF data is corrupt"));
}

TEST(PcdCompressedHuge, DeclaredSizeBeyondWhatLzfCanExpandFailsFast) {
  // 10^8 points (1.2 GB uncompressed) over 10 bytes: refused before anything is allocated.
  std::string body;
  append_raw<std::uint32_t>(body, 10);
  append_raw<std::uint32_t>(body, 1200000000u);
  body += std::string(10, '\0');
  const std::string text =
      header("x y z", "4 4 4", "F F F", "1 1 1", 100000000, 1, "binary_compressed") + body;
  EXPECT_THAT(input_error_of([&] { parse(text); }),
              HasSubstr("scan.pcd: DATA binary_compressed: uncompressed size 1200000000 is more "
                        "than LZF can expand 10 bytes (compressed size) to"));
}

TEST(PcdCompressedHuge, UncompressedSizeOver4GiB) {
  std::string body(8, '\0');
  const std::string text =
      header("x y z", "4 4 4", "F F F", "1 1 1", 400000000, 1, "binary_compressed") + body;
  EXPECT_THAT(input_error_of([&] { parse(text); }),
              HasSubstr("scan.pcd: DATA binary_compressed: POINTS (400000000) x 12 bytes per "
                        "point does not fit the 4-byte uncompressed size"));
}

}  // namespace
}  // namespace ugrasp::lzf_pcd_test
