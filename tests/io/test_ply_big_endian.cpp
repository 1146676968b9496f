// PLY `format binary_big_endian 1.0`: the same points as the little-endian file of the same
// cloud, through float and double coordinates, other scalar properties and list properties.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "io/io_test_util.hpp"
#include "ugrasp/io/point_cloud.hpp"

namespace ugrasp {
namespace {

using test::input_error_of;
using ::testing::HasSubstr;

// Appends v in the given byte order.
template <class T>
void put(std::string& s, T v, std::endian order) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (order != std::endian::native) std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}

// Three vertices (double x, short label, float y, double z, uchar list of ints) and one face.
std::string ply(std::endian order) {
  std::string s = std::string("ply\nformat ") +
                  (order == std::endian::big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex 3\nproperty double x\nproperty int16 label\n"
                  "property float y\nproperty double z\nproperty list uchar int32 tags\n"
                  "element face 1\nproperty list uint16 uint32 vertex_indices\nend_header\n";
  for (int i = 0; i < 3; ++i) {
    put<double>(s, -0.3 + 0.01 * i, order);
    put<std::int16_t>(s, static_cast<std::int16_t>(-7 * i), order);
    put<float>(s, 0.1f * static_cast<float>(i), order);
    put<double>(s, 0.05 / (i + 1), order);
    put<std::uint8_t>(s, static_cast<std::uint8_t>(i), order);  // i tags
    for (int t = 0; t < i; ++t) put<std::int32_t>(s, 1000 * t, order);
  }
  put<std::uint16_t>(s, 3, order);
  for (std::uint32_t v = 0; v < 3; ++v) put<std::uint32_t>(s, v, order);
  return s;
}

TEST(PlyBigEndian, ReadsTheSamePointsAsLittleEndian) {
  const PointCloud big =
      io::parse_point_cloud(ply(std::endian::big), io::CloudFormat::kPly, "b.ply");
  const PointCloud little =
      io::parse_point_cloud(ply(std::endian::little), io::CloudFormat::kPly, "l.ply");
  ASSERT_EQ(big.size(), 3u);
  ASSERT_EQ(little.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(big.points[i], little.points[i]) << i;
    EXPECT_EQ(big.points[i], Vec3(-0.3 + 0.01 * i, 0.1f * static_cast<float>(i), 0.05 / (i + 1)))
        << i;
  }
}

TEST(PlyBigEndian, TruncatedAndNonFiniteAreErrors) {
  const std::string full = ply(std::endian::big);
  EXPECT_THAT(input_error_of([&] {
                io::parse_point_cloud(full.substr(0, full.size() - 5), io::CloudFormat::kPly,
                                      "b.ply");
              }),
              HasSubstr("b.ply: truncated body"));
  std::string nan_y =
      "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  put<float>(nan_y, 1.0f, std::endian::big);
  put<float>(nan_y, std::nanf(""), std::endian::big);
  put<float>(nan_y, 2.0f, std::endian::big);
  EXPECT_THAT(input_error_of([&] { io::parse_point_cloud(nan_y, io::CloudFormat::kPly, "b.ply"); }),
              HasSubstr("b.ply: vertex 0: coordinate y is not finite (NaN)"));
}

}  // namespace
}  // namespace ugrasp
