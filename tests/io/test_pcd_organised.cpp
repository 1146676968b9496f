// Organised PCD clouds from depth cameras (WIDTH x HEIGHT, missing depth as x = y = z = NaN):
// the reader skips those points and counts them; NaN in only some coordinates, and NaN in PLY or
// .xyz, stays an error naming the line or point (docs/io.md).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "io/io_test_util.hpp"
#include "ugrasp/io/point_cloud.hpp"

namespace ugrasp {
namespace {

using test::input_error_of;
using ::testing::HasSubstr;

template <class T>
void put_le(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));  // the test machines are little-endian, as PCD binary is
}

// A 3 x 2 organised cloud with an intensity field after x y z.
const std::string kOrganisedHead =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\n"
    "COUNT 1 1 1 1\nWIDTH 3\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 6\n";

PointCloud parse_pcd(const std::string& text) {
  return io::parse_point_cloud(text, io::CloudFormat::kPcd, "depth.pcd");
}

TEST(PcdOrganised, AsciiSkipsAllNanPointsAndCountsThem) {
  const PointCloud c = parse_pcd(kOrganisedHead +
                                 "DATA ascii\n"
                                 "0.1 0.2 0.5 7\n"
                                 "nan nan nan 0\n"
                                 "0.3 0.2 0.6 7\n"
                                 "NaN NaN NaN nan\n"
                                 "0.1 0.4 0.7 8\n"
                                 "0.3 0.4 0.8 9\n");
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c.skipped_nan_points, 2u);
  // The valid points keep their order.
  EXPECT_EQ(c.points[0], Vec3(0.1f, 0.2f, 0.5f));
  EXPECT_EQ(c.points[1], Vec3(0.3f, 0.2f, 0.6f));
  EXPECT_EQ(c.points[2], Vec3(0.1f, 0.4f, 0.7f));
  EXPECT_EQ(c.points[3], Vec3(0.3f, 0.4f, 0.8f));
}

TEST(PcdOrganised, BinarySkipsAllNanPointsAndCountsThem) {
  std::string bin = kOrganisedHead + "DATA binary\n";
  for (int i = 0; i < 6; ++i) {
    const bool missing = i % 3 == 1;  // one pixel of each row without depth
    for (int k = 0; k < 3; ++k)
      put_le<float>(bin, missing ? std::nanf("") : 0.125f * static_cast<float>(i + k));
    put_le<float>(bin, 1.0f);
  }
  const PointCloud c = parse_pcd(bin);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c.skipped_nan_points, 2u);
  EXPECT_EQ(c.points[1], Vec3(0.25, 0.375, 0.5));    // point 2
  EXPECT_EQ(c.points[3], Vec3(0.625, 0.75, 0.875));  // point 5
}

TEST(PcdOrganised, AnAllNanCloudReadsAsEmpty) {
  std::string text = kOrganisedHead + "DATA ascii\n";
  for (int i = 0; i < 6; ++i) text += "nan nan nan 0\n";
  const PointCloud c = parse_pcd(text);
  EXPECT_TRUE(c.empty());
  EXPECT_EQ(c.skipped_nan_points, 6u);
}

TEST(PcdOrganised, NanInSomeCoordinatesIsAnErrorNamingThePoint) {
  const std::string ok = "0.1 0.2 0.5 7\n";
  EXPECT_THAT(
      input_error_of([&] {
        parse_pcd(kOrganisedHead + "DATA ascii\n" + ok + ok + "0.1 nan 0.5 7\n" + ok + ok + ok);
      }),
      HasSubstr("depth.pcd: line 14: point 2: coordinate y is not finite (NaN)"));
  // NaN with Inf is not a missing point either.
  EXPECT_THAT(
      input_error_of([&] {
        parse_pcd(kOrganisedHead + "DATA ascii\n" + ok + "nan nan inf 0\n" + ok + ok + ok + ok);
      }),
      HasSubstr("point 1: coordinate x is not finite (NaN)"));
  std::string bin = kOrganisedHead + "DATA binary\n";
  for (int i = 0; i < 6; ++i) {
    put_le<float>(bin, i == 4 ? std::nanf("") : 0.5f);
    put_le<float>(bin, 0.5f);
    put_le<float>(bin, i == 4 ? std::nanf("") : 0.5f);
    put_le<float>(bin, 0.0f);
  }
  EXPECT_THAT(input_error_of([&] { parse_pcd(bin); }),
              HasSubstr("depth.pcd: point 4: coordinate x is not finite (NaN)"));
}

TEST(PcdOrganised, AllNanStaysAnErrorInPlyAndXyz) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n1 2 3\nnan nan nan\n";
  EXPECT_THAT(
      input_error_of([&] { io::parse_point_cloud(ply, io::CloudFormat::kPly, "depth.ply"); }),
      HasSubstr("depth.ply: line 9: vertex 1: coordinate x is not finite (NaN)"));
  EXPECT_THAT(input_error_of([&] {
                io::parse_point_cloud("1 2 3\nnan nan nan\n", io::CloudFormat::kXyz, "depth.xyz");
              }),
              HasSubstr("depth.xyz: line 2"));
}

}  // namespace
}  // namespace ugrasp
