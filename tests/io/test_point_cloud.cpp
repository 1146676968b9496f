// Point-cloud I/O: round trips for every format and variant, files with extra properties and
// other elements, a real PLY from Debian, and one test per kind of bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "io/io_test_util.hpp"
#include "ugrasp/core/point_set.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/io/point_cloud.hpp"

namespace ugrasp {
namespace {

using test::input_error_of;
using test::ScratchDir;
using test::write_bytes;
using ::testing::HasSubstr;

static_assert(PointSet<PointCloud>);
static_assert(PointSet<std::vector<Vec3>>);
static_assert(!PointSet<std::vector<double>>);

struct MyCloud {  // a user's own type: size() + point(i)
  std::vector<float> xyz;
  std::size_t size() const { return xyz.size() / 3; }
  Vec3 point(std::size_t i) const { return {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}; }
};
static_assert(PointSet<MyCloud>);

TEST(PointSet, AccessorsReadEveryKind) {
  const MyCloud mine{{1, 2, 3, 4, 5, 6}};
  EXPECT_EQ(point_count(mine), 2u);
  EXPECT_EQ(point_at(mine, 1), Vec3(4, 5, 6));
  const std::vector<Vec3> v{Vec3(1, 0, 0), Vec3(0, 2, 0)};
  EXPECT_EQ(point_count(v), 2u);
  EXPECT_EQ(point_at(v, 1), Vec3(0, 2, 0));
  PointCloud c;
  c.points = v;
  EXPECT_EQ(point_at(c, 0), Vec3(1, 0, 0));
}

PointCloud random_cloud(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i)
    c.points.emplace_back(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-1, 1e-3));
  // Values that stress text formatting: tiny, huge, negative zero, exact halves.
  c.points.emplace_back(1e-30, -1e30, -0.0);
  c.points.emplace_back(0.5, -0.25, 123456.789);
  return c;
}

// Each coordinate rounded to float. Not inlined on purpose: GCC 12.2's SLP vectoriser at -O2
// drops the double->float->double rounding of x and y when this is inlined into the round-trip
// loop below (seen in the object code; -fno-tree-slp-vectorize makes it go away).
[[gnu::noinline]] double round_to_float(double v) { return static_cast<float>(v); }
Vec3 as_float(const Vec3& p) {
  return {round_to_float(p.x()), round_to_float(p.y()), round_to_float(p.z())};
}

struct Variant {
  const char* ext;
  bool binary;
  bool dbl;
};

class RoundTrip : public ::testing::TestWithParam<Variant> {};

TEST_P(RoundTrip, PointsComeBackBitExact) {
  const Variant v = GetParam();
  ScratchDir dir("io");
  const std::string path = dir.file(std::string("cloud") + v.ext);
  PointCloud c = random_cloud(500, 7);
  c.viewpoint = Pose(Quat(0.9, 0.1, -0.3, 0.2).normalized(), Vec3(0.1, -0.2, 0.35));
  io::CloudWriteOptions opt;
  opt.binary = v.binary;
  opt.double_precision = v.dbl;
  io::write_point_cloud(path, c, opt);
  const PointCloud r = io::read_point_cloud(path);
  ASSERT_EQ(r.size(), c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    Vec3 want = c.points[i];
    if (!v.dbl) want = as_float(want);
    // .xyz has no type information: the shortest float text reads back as a double that
    // rounds to the same float.
    const bool untyped_float = !v.dbl && std::string(v.ext) == ".xyz";
    ASSERT_EQ(untyped_float ? as_float(r.points[i]) : r.points[i], want) << "point " << i;
  }
  ASSERT_TRUE(r.viewpoint.has_value());
  EXPECT_EQ(r.viewpoint->translation, c.viewpoint->translation);
  if (std::string(v.ext) != ".xyz") {  // .xyz records the position only
    EXPECT_LT(rotation_angle(r.viewpoint->rotation, c.viewpoint->rotation), 1e-12);
  }
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

INSTANTIATE_TEST_SUITE_P(
    AllFormats, RoundTrip,
    ::testing::Values(Variant{".ply", true, false}, Variant{".ply", true, true},
                      Variant{".ply", false, false}, Variant{".ply", false, true},
                      Variant{".pcd", true, false}, Variant{".pcd", true, true},
                      Variant{".pcd", false, false}, Variant{".pcd", false, true},
                      Variant{".xyz", false, false}, Variant{".xyz", false, true}),
    [](const auto& p) {
      return std::string(p.param.ext + 1) + (p.param.binary ? "_binary" : "_ascii") +
             (p.param.dbl ? "_double" : "_float");
    });

TEST(PointCloudIo, EmptyCloudRoundTrips) {
  ScratchDir dir("io");
  for (const char* ext : {".ply", ".pcd", ".xyz"}) {
    for (bool binary : {true, false}) {
      const std::string path = dir.file(std::string("empty") + ext);
      io::CloudWriteOptions opt;
      opt.binary = binary;
      io::write_point_cloud(path, PointCloud{}, opt);
      EXPECT_EQ(io::read_point_cloud(path).size(), 0u) << ext;
    }
  }
}

TEST(PointCloudIo, ExtensionIsCaseInsensitive) {
  ScratchDir dir("io");
  const PointCloud c = random_cloud(3, 1);
  for (const char* name : {"A.PLY", "b.Pcd", "c.XyZ"}) {
    io::write_point_cloud(dir.file(name), c);
    EXPECT_EQ(io::read_point_cloud(dir.file(name)).size(), c.size()) << name;
  }
  EXPECT_EQ(io::cloud_format_from_path("dir.v2/x.PLY"), io::CloudFormat::kPly);
  EXPECT_THAT(input_error_of([&] { io::cloud_format_from_path("dir.ply/cloud"); }),
              HasSubstr("unknown point-cloud file extension (none)"));
  EXPECT_THAT(input_error_of([&] { io::read_point_cloud(dir.file("c.txt")); }),
              HasSubstr("'.txt' (expected .ply, .pcd or .xyz)"));
}

// --- PLY files written by other tools -----------------------------------------------------

template <class T>
void put(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

TEST(PlyRead, BinaryWithExtraPropertiesListsAndElements) {
  // A camera element before the vertices, every scalar type around x/y/z, a list inside the
  // vertex element, then faces and edges that must be skipped byte-exactly.
  std::string s =
      "ply\nformat binary_little_endian 1.0\ncomment made by hand\nobj_info test\n"
      "element camera 1\nproperty float view_px\nproperty float view_py\nproperty float view_pz\n"
      "property int focal\n"
      "element vertex 2\nproperty uchar red\nproperty float x\nproperty short s\n"
      "property double y\nproperty list uchar int16 tags\nproperty float z\nproperty uint u\n"
      "property char c\nproperty ushort us\nproperty int i\nproperty float64 f\n"
      "element face 2\nproperty list uchar int vertex_indices\nproperty uint8 flags\n"
      "element edge 1\nproperty int vertex1\nproperty int32 vertex2\nend_header\n";
  put<float>(s, 0.25f);
  put<float>(s, -1.5f);
  put<float>(s, 2.0f);
  put<std::int32_t>(s, 500);
  const double ys[2] = {0.1, -0.7};
  for (int i = 0; i < 2; ++i) {
    put<std::uint8_t>(s, 200);
    put<float>(s, 0.5f + static_cast<float>(i));
    put<std::int16_t>(s, -3);
    put<double>(s, ys[i]);
    put<std::uint8_t>(s, static_cast<std::uint8_t>(i + 1));  // list of i+1 int16
    for (int k = 0; k <= i; ++k) put<std::int16_t>(s, static_cast<std::int16_t>(k));
    put<float>(s, -2.0f * static_cast<float>(i + 1));
    put<std::uint32_t>(s, 7);
    put<std::int8_t>(s, -1);
    put<std::uint16_t>(s, 9);
    put<std::int32_t>(s, -100);
    put<double>(s, 1e300);
  }
  for (int f = 0; f < 2; ++f) {
    put<std::uint8_t>(s, 3);
    for (int k = 0; k < 3; ++k) put<std::int32_t>(s, k);
    put<std::uint8_t>(s, 1);
  }
  put<std::int32_t>(s, 0);
  put<std::int32_t>(s, 1);
  const PointCloud c = io::parse_point_cloud(s, io::CloudFormat::kPly, "mem.ply");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.points[0], Vec3(0.5, 0.1, -2.0));
  EXPECT_EQ(c.points[1], Vec3(1.5, -0.7, -4.0));
  ASSERT_TRUE(c.viewpoint.has_value());
  EXPECT_EQ(c.viewpoint->translation, Vec3(0.25, -1.5, 2.0));
}

TEST(PlyRead, AsciiWithFacesAndCrLf) {
  const std::string s =
      "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty double x\r\nproperty double y\r\n"
      "property double z\r\nproperty uchar red\r\nelement face 1\r\n"
      "property list uchar int vertex_indices\r\nend_header\r\n"
      "0 0 0 255\r\n1e-3 +2 -3.5 0\r\n\r\n0.1 0.2 0.3 7\r\n3 0 1 2\r\n";
  const PointCloud c = io::parse_point_cloud(s, io::CloudFormat::kPly, "mem.ply");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.points[1], Vec3(1e-3, 2, -3.5));
  EXPECT_EQ(c.points[2], Vec3(0.1, 0.2, 0.3));
  EXPECT_FALSE(c.viewpoint.has_value());
}

TEST(PlyRead, DebianBunny) {
  const std::string path = "/usr/share/doc/opencv-doc/examples/viz/data/bunny.ply";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not installed (opencv-doc)";
  const PointCloud c = io::read_point_cloud(path);
  // The header says "element vertex 1889" (x y z confidence intensity) and 3851 faces.
  ASSERT_EQ(c.size(), 1889u);
  EXPECT_EQ(c.points[0], as_float(Vec3(-0.0369122, 0.127512, 0.00276757)));
  Eigen::AlignedBox3d box;
  for (const Vec3& p : c.points) box.extend(p);
  // The Stanford bunny at its original scale: about 15 cm wide.
  EXPECT_NEAR(box.sizes().maxCoeff(), 0.155, 0.01);
}

// --- Bad input: one test per kind ---------------------------------------------------------

std::string ply_error(const std::string& text) {
  return input_error_of([&] { io::parse_point_cloud(text, io::CloudFormat::kPly, "bad.ply"); });
}
std::string pcd_error(const std::string& text) {
  return input_error_of([&] { io::parse_point_cloud(text, io::CloudFormat::kPcd, "bad.pcd"); });
}
std::string xyz_error(const std::string& text) {
  return input_error_of([&] { io::parse_point_cloud(text, io::CloudFormat::kXyz, "bad.xyz"); });
}

const std::string kPlyAsciiHead =
    "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
    "property float z\nend_header\n";
const std::string kPlyBinHead =
    "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
    "property float y\nproperty float z\nend_header\n";

TEST(BadInput, MissingFile) {
  ScratchDir dir("io");
  const std::string path = dir.file("nope.ply");
  const std::string msg = input_error_of([&] { io::read_point_cloud(path); });
  EXPECT_THAT(msg, HasSubstr(path));
  EXPECT_THAT(msg, HasSubstr("no such file"));
  EXPECT_THAT(input_error_of([&] { io::read_point_cloud(dir.path().string() + "/"); }),
              HasSubstr("unknown point-cloud file extension"));
  std::filesystem::create_directory(dir.file("dir.pcd"));
  EXPECT_THAT(input_error_of([&] { io::read_point_cloud(dir.file("dir.pcd")); }),
              HasSubstr("not a regular file"));
}

TEST(BadInput, PlyMalformedHeader) {
  EXPECT_THAT(ply_error("PLY\nformat ascii 1.0\n"), HasSubstr("bad.ply: line 1: not a PLY file"));
  EXPECT_THAT(ply_error("ply\nformat ascii 2.0\nend_header\n"),
              HasSubstr("line 2: unsupported PLY version '2.0'"));
  EXPECT_THAT(ply_error("ply\nformat binary_middle_endian 1.0\nend_header\n"),
              HasSubstr("line 2: unknown format 'binary_middle_endian'"));
  EXPECT_THAT(ply_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"),
              HasSubstr("no 'end_header' line (file ends at line 4)"));
  EXPECT_THAT(ply_error("ply\nformat ascii 1.0\nelement vertex -3\nend_header\n"),
              HasSubstr("line 3: element 'vertex' count '-3' is not a non-negative integer"));
  EXPECT_THAT(ply_error("ply\nformat ascii 1.0\nproperty float x\nend_header\n"),
              HasSubstr("line 3: property before any element"));
  EXPECT_THAT(ply_error("ply\nformat ascii 1.0\nelement vertex 1\nsize 4\nend_header\n"),
              HasSubstr("line 4: unknown header keyword 'size'"));
  EXPECT_THAT(ply_error("ply\nelement vertex 0\nproperty float x\nproperty float y\n"
                        "property float z\nend_header\n"),
              HasSubstr("no 'format' line"));
  EXPECT_THAT(ply_error("ply\nformat ascii 1.0\nelement face 0\nend_header\n"),
              HasSubstr("no 'vertex' element"));
  EXPECT_THAT(ply_error("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                        "property float x\nend_header\n"),
              HasSubstr("line 5: property 'x' is declared twice"));
  EXPECT_THAT(ply_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty list float int x\n"
                        "end_header\n"),
              HasSubstr("line 4: list count type 'float' must be an integer type"));
}

TEST(BadInput, PlyUnknownPropertyType) {
  EXPECT_THAT(ply_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\n"
                        "end_header\n"),
              HasSubstr("bad.ply: line 4: unknown property type 'float128'"));
  EXPECT_THAT(ply_error("ply\nformat ascii 1.0\nelement face 1\nproperty list uchar quad v\n"
                        "end_header\n"),
              HasSubstr("line 4: unknown property type 'quad'"));
}

TEST(BadInput, PlyNoXyz) {
  EXPECT_THAT(ply_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                        "property float z\nend_header\n0 0\n"),
              HasSubstr("line 3: element 'vertex' has no 'y' property"));
  EXPECT_THAT(ply_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                        "property int y\nproperty float z\nend_header\n0 0 0\n"),
              HasSubstr("vertex property 'y' must be a float or double scalar"));
}

TEST(BadInput, PlyTruncatedBody) {
  EXPECT_THAT(ply_error(kPlyAsciiHead + "1 2 3\n"),
              HasSubstr("truncated body: the header declares 2 'vertex' elements but the file "
                        "ends after 1 of them"));
  EXPECT_THAT(ply_error(kPlyAsciiHead + "1 2 3\n4 5\n"),
              HasSubstr("line 9: 'vertex' 1 has 2 values, fewer than its properties need"));
  std::string bin = kPlyBinHead;
  for (int i = 0; i < 5; ++i) put<float>(bin, 1.0f);  // 5 of the 6 floats
  EXPECT_THAT(ply_error(bin), HasSubstr("truncated body: 'vertex' 1 of 2 extends past the end"));
  // A face list whose length runs past the end of the file.
  std::string faces =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 3; ++i) put<float>(faces, 0.0f);
  put<std::uint8_t>(faces, 200);
  put<std::int32_t>(faces, 1);
  EXPECT_THAT(ply_error(faces), HasSubstr("truncated body: 'face' 0 of 1"));
}

TEST(BadInput, PlyCountMismatch) {
  EXPECT_THAT(ply_error(kPlyAsciiHead + "1 2 3\n4 5 6\n7 8 9\n"),
              HasSubstr("line 10: data after the last declared element"));
  EXPECT_THAT(ply_error(kPlyAsciiHead + "1 2 3 4\n4 5 6\n"),
              HasSubstr("line 8: 'vertex' 0 has 4 values but its properties take 3"));
  std::string bin = kPlyBinHead;
  for (int i = 0; i < 7; ++i) put<float>(bin, 1.0f);
  EXPECT_THAT(ply_error(bin), HasSubstr("4 bytes after the last declared element"));
  // A face whose list length disagrees with the values on its line.
  EXPECT_THAT(ply_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                        "property float y\nproperty float z\nelement face 1\n"
                        "property list uchar int vertex_indices\nend_header\n0 0 0\n4 0 1 2\n"),
              HasSubstr("line 11: 'face' 0: list 'vertex_indices' declares 4 items but the line "
                        "has only 3"));
  std::string neg =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list char int vertex_indices\nend_header\n";
  for (int i = 0; i < 3; ++i) put<float>(neg, 0.0f);
  put<std::int8_t>(neg, -2);
  EXPECT_THAT(ply_error(neg), HasSubstr("'face' 0: list 'vertex_indices' has a negative length"));
}

TEST(BadInput, PlyNonFiniteCoordinates) {
  EXPECT_THAT(ply_error(kPlyAsciiHead + "1 2 3\n4 nan 6\n"),
              HasSubstr("bad.ply: line 9: vertex 1: coordinate y is not finite (NaN)"));
  EXPECT_THAT(ply_error(kPlyAsciiHead + "1 2 3\n4 5 1e39\n"),
              HasSubstr("line 9: vertex 1: coordinate z is not finite (Inf)"));
  std::string bin = kPlyBinHead;
  put<float>(bin, std::numeric_limits<float>::infinity());
  for (int i = 0; i < 5; ++i) put<float>(bin, 1.0f);
  EXPECT_THAT(ply_error(bin), HasSubstr("vertex 0: coordinate x is not finite (Inf)"));
  EXPECT_THAT(ply_error(kPlyAsciiHead + "1 2 3\n4 x 6\n"),
              HasSubstr("line 9: 'vertex' 1: property 'y' value 'x' is not a valid number"));
  // With skip_non_finite the bad point is dropped instead.
  io::CloudReadOptions skip;
  skip.skip_non_finite = true;
  const PointCloud c = io::parse_point_cloud(kPlyAsciiHead + "1 2 3\n4 nan 6\n",
                                             io::CloudFormat::kPly, "x.ply", skip);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c.points[0], Vec3(1, 2, 3));
}

const std::string kPcdHead =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
    "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\n";

TEST(PcdRead, GeneralFieldsAsciiAndBinary) {
  // Fields of every type and count around x, y, z; a double z; padding "_".
  const std::string head =
      "VERSION .7\nFIELDS normal x _ y z label\nSIZE 4 4 1 8 8 2\nTYPE F F U F F I\n"
      "COUNT 3 1 2 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 1 2 3 0 0 0 1\nPOINTS 2\n";
  const PointCloud a = io::parse_point_cloud(
      head + "DATA ascii\n0 0 1 0.5 7 7 0.25 -1 -4\nnan nan nan 1.5 0 0 0.125 2 3\n",
      io::CloudFormat::kPcd, "a.pcd");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a.points[0], Vec3(0.5, 0.25, -1));
  EXPECT_EQ(a.points[1], Vec3(1.5, 0.125, 2));
  ASSERT_TRUE(a.viewpoint);
  EXPECT_EQ(a.viewpoint->translation, Vec3(1, 2, 3));
  EXPECT_NEAR(std::abs(a.viewpoint->rotation.z()), 1.0, 1e-15);

  std::string bin = head + "DATA binary\n";
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 3; ++k) put<float>(bin, std::nanf(""));
    put<float>(bin, 10.0f + static_cast<float>(i));
    put<std::uint8_t>(bin, 0);
    put<std::uint8_t>(bin, 0);
    put<double>(bin, 0.1 * i);
    put<double>(bin, -0.3);
    put<std::int16_t>(bin, -5);
  }
  const PointCloud b = io::parse_point_cloud(bin, io::CloudFormat::kPcd, "b.pcd");
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b.points[1], Vec3(11.0, 0.1, -0.3));
}

TEST(BadInput, PcdMalformedHeader) {
  EXPECT_THAT(pcd_error("VERSION 0.5\n"),
              HasSubstr("bad.pcd: line 1: header field VERSION: only PCD v0.7"));
  EXPECT_THAT(pcd_error("FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 0\nPOINTS 0\nDATA ascii\n"),
              HasSubstr("line 2: header field SIZE has 2 entries but FIELDS has 3"));
  EXPECT_THAT(pcd_error("FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 0\nPOINTS 0\nDATA ascii\n"),
              HasSubstr("line 2: header field SIZE of 'z' is '3'"));
  EXPECT_THAT(pcd_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F D\nWIDTH 0\nPOINTS 0\nDATA ascii\n"),
              HasSubstr("line 3: header field TYPE of 'z' is 'D' (expected F, I or U)"));
  EXPECT_THAT(pcd_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 0 1\nWIDTH 0\nPOINTS 0\n"
                        "DATA ascii\n"),
              HasSubstr("line 4: header field COUNT of 'y' is '0'"));
  EXPECT_THAT(pcd_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 2\nPOINTS 5\n"
                        "DATA ascii\n"),
              HasSubstr("header field POINTS (5) does not match WIDTH x HEIGHT (3 x 2)"));
  EXPECT_THAT(pcd_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nPOINTS 0\n"),
              HasSubstr("no DATA line"));
  EXPECT_THAT(pcd_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 0\nDATA ascii\n"),
              HasSubstr("no WIDTH line"));
  EXPECT_THAT(pcd_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nWIDTH 1\n"),
              HasSubstr("line 5: header field WIDTH appears twice"));
  EXPECT_THAT(pcd_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nPOINTS 0\n"
                        "VIEWPOINT 0 0 0 0 0 0 0\nDATA ascii\n"),
              HasSubstr("line 6: VIEWPOINT: quaternion (qw, qx, qy, qz) is zero"));
  EXPECT_THAT(pcd_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nPOINTS 0\nDATA lzf\n"),
              HasSubstr("line 6: header field DATA: unknown encoding 'lzf'"));
  EXPECT_THAT(pcd_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nPOINTS 0\n"
                        "DATA binary_compressed\n"),
              HasSubstr("truncated body: DATA binary_compressed: the body must start with two "
                        "4-byte sizes"));
  EXPECT_THAT(pcd_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nPOINTS 0\nSCALE 1\n"),
              HasSubstr("line 6: unknown header field 'SCALE'"));
}

TEST(BadInput, PcdNoXyz) {
  EXPECT_THAT(pcd_error("FIELDS x z\nSIZE 4 4\nTYPE F F\nWIDTH 0\nPOINTS 0\nDATA ascii\n"),
              HasSubstr("header field FIELDS has no 'y' field"));
  EXPECT_THAT(pcd_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F I F\nWIDTH 0\nPOINTS 0\nDATA ascii\n"),
              HasSubstr("field 'y' must have TYPE F and COUNT 1"));
}

TEST(BadInput, PcdTruncatedBody) {
  EXPECT_THAT(pcd_error(kPcdHead + "DATA ascii\n1 2 3 4\n"),
              HasSubstr("truncated body: the header's POINTS is 2 but the file has 1 data lines"));
  EXPECT_THAT(pcd_error(kPcdHead + "DATA ascii\n1 2 3 4\n1 2 3\n"),
              HasSubstr("line 13: point 1 has 3 values, the header's FIELDS/COUNT need 4"));
  std::string bin = kPcdHead + "DATA binary\n";
  for (int i = 0; i < 6; ++i) put<float>(bin, 1.0f);
  EXPECT_THAT(pcd_error(bin), HasSubstr("truncated body: point 1 of 2 extends past the end"));
}

TEST(BadInput, PcdCountMismatch) {
  EXPECT_THAT(pcd_error(kPcdHead + "DATA ascii\n1 2 3 4\n1 2 3 4\n1 2 3 4\n"),
              HasSubstr("line 14: more data lines than the header's POINTS (2)"));
  std::string bin = kPcdHead + "DATA binary\n";
  for (int i = 0; i < 9; ++i) put<float>(bin, 1.0f);
  EXPECT_THAT(pcd_error(bin), HasSubstr("4 bytes after the last point"));
}

TEST(BadInput, PcdNonFiniteCoordinates) {
  EXPECT_THAT(pcd_error(kPcdHead + "DATA ascii\n1 2 3 4\n1 2 inf 4\n"),
              HasSubstr("bad.pcd: line 13: point 1: coordinate z is not finite (Inf)"));
  std::string bin = kPcdHead + "DATA binary\n";
  put<float>(bin, 1.0f);
  put<float>(bin, std::nanf(""));
  for (int i = 0; i < 6; ++i) put<float>(bin, 1.0f);
  EXPECT_THAT(pcd_error(bin), HasSubstr("point 0: coordinate y is not finite (NaN)"));
  EXPECT_THAT(pcd_error(kPcdHead + "DATA ascii\n1 2 3 4\n1 2 3 -4\n"),
              HasSubstr("line 13: point 1: field 'rgb' value '-4' is not a valid number"));
}

TEST(XyzRead, CommentsBlankLinesExtraColumns) {
  const PointCloud c = io::parse_point_cloud(
      "# a comment\n\n  1 2 3 0 0 1  # trailing\n4,5,6,0,1,0\r\n\t7e-1 8 9 1 0 0\n",
      io::CloudFormat::kXyz, "a.xyz");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.points[1], Vec3(4, 5, 6));
  EXPECT_EQ(c.points[2], Vec3(0.7, 8, 9));
}

TEST(BadInput, XyzMalformedLines) {
  EXPECT_THAT(xyz_error("1 2 3\n1 2\n"), HasSubstr("bad.xyz: line 2: point 1 has 2 values"));
  EXPECT_THAT(xyz_error("1 2 3\n1 2 3 4\n"),
              HasSubstr("line 2: point 1 has 4 columns but the first data line has 3"));
  EXPECT_THAT(xyz_error("# x\n1 2 3\n1 2 z\n"),
              HasSubstr("line 3: point 1: column 3 value 'z' is not a number"));
  EXPECT_THAT(xyz_error("1 2 3\n\n-inf 2 3\n"),
              HasSubstr("line 3: point 1: coordinate x is not finite (Inf)"));
}

TEST(BadInput, WriteRejectsNonFiniteAndLeavesNoFile) {
  ScratchDir dir("io");
  PointCloud c = random_cloud(4, 3);
  c.points[2].y() = std::nan("");
  const std::string path = dir.file("out.ply");
  EXPECT_THAT(input_error_of([&] { io::write_point_cloud(path, c); }),
              HasSubstr("point 2 is not finite"));
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_THAT(input_error_of([&] { io::write_point_cloud(dir.file("missing/x.ply"), {}); }),
              HasSubstr("cannot open for writing"));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(BadInput, HugeDeclaredCountsDoNotAllocate) {
  // A header that declares 10^18 vertices over a 12-byte body must fail fast and cleanly.
  std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000000000\n"
      "property float x\nproperty float y\nproperty float z\nend_header\n";
  for (int i = 0; i < 3; ++i) put<float>(bin, 1.0f);
  EXPECT_THAT(ply_error(bin), HasSubstr("truncated body: 'vertex' 1 of 1000000000000000000"));
  EXPECT_THAT(
      ply_error("ply\nformat ascii 1.0\nelement vertex 1000000000000000000\n"
                "property float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n"),
      HasSubstr("ends after 1 of them"));
  EXPECT_THAT(pcd_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1000000000000\n"
                        "POINTS 1000000000000\nDATA binary\n"),
              HasSubstr("truncated body: point 0 of 1000000000000"));
}

}  // namespace
}  // namespace ugrasp

namespace ugrasp {
namespace {

// Random corruptions of valid files (byte changes, truncations, duplicated spans) must give a
// cloud or an InputError: never a crash, a hang or another exception (run under ASan/UBSan in CI).
TEST(BadInput, CorruptedFilesOnlyEverThrowInputError) {
  PointCloud c = random_cloud(40, 11);
  c.viewpoint = Pose(Quat::Identity(), Vec3(0.1, 0.2, 0.3));
  std::vector<std::pair<io::CloudFormat, std::string>> seeds;
  for (bool binary : {true, false})
    for (bool dbl : {true, false}) {
      io::CloudWriteOptions o;
      o.binary = binary;
      o.double_precision = dbl;
      seeds.emplace_back(io::CloudFormat::kPly,
                         io::format_point_cloud(c, io::CloudFormat::kPly, o));
      seeds.emplace_back(io::CloudFormat::kPcd,
                         io::format_point_cloud(c, io::CloudFormat::kPcd, o));
    }
  seeds.emplace_back(io::CloudFormat::kXyz, io::format_point_cloud(c, io::CloudFormat::kXyz));
  // A PLY with faces, so that list lengths get corrupted too.
  std::string faces =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 9; ++i) put<float>(faces, 0.1f * static_cast<float>(i));
  for (int f = 0; f < 2; ++f) {
    put<std::uint8_t>(faces, 3);
    for (int k = 0; k < 3; ++k) put<std::int32_t>(faces, k);
  }
  seeds.emplace_back(io::CloudFormat::kPly, faces);

  Rng rng(2024);
  int parsed = 0, rejected = 0;
  for (int trial = 0; trial < 6000; ++trial) {
    const auto& [format, original] = seeds[rng.below(seeds.size())];
    std::string s = original;
    const int edits = 1 + static_cast<int>(rng.below(4));
    for (int e = 0; e < edits && !s.empty(); ++e) {
      const std::size_t at = rng.below(s.size());
      switch (rng.below(5)) {
        case 0:
          s[at] = static_cast<char>(rng.below(256));
          break;
        case 1:
          s[at] = "0123456789 -.e\nnaif,#"[rng.below(21)];
          break;
        case 2:
          s.resize(at);
          break;
        case 3:
          s.insert(at, s.substr(rng.below(s.size()), rng.below(16)));
          break;
        default:
          s.erase(at, rng.below(8));
      }
    }
    try {
      const PointCloud r = io::parse_point_cloud(s, format, "fuzz");
      for (const Vec3& p : r.points) ASSERT_TRUE(p.allFinite());
      ++parsed;
    } catch (const InputError& e) {
      ASSERT_THAT(std::string(e.what()), HasSubstr("fuzz"));
      ++rejected;
    }
  }
  // Both outcomes occur (a test that cannot fail would show only one).
  EXPECT_GT(parsed, 100);
  EXPECT_GT(rejected, 1000);
}

}  // namespace
}  // namespace ugrasp
