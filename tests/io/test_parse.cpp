// The command-line value parsers every sub-command shares (io/parse.hpp) and the atomic writer's
// messages (io/output_file.hpp).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>

#include "io/io_test_util.hpp"
#include "ugrasp/io/output_file.hpp"
#include "ugrasp/io/parse.hpp"
#include "ugrasp/io/point_cloud.hpp"

namespace ugrasp {
namespace {

using test::input_error_of;
using test::ScratchDir;
using ::testing::HasSubstr;

TEST(Parse, Numbers) {
  EXPECT_EQ(io::parse_numbers("1,-2.5,3e-2", 3, "--x"), (std::vector<double>{1, -2.5, 0.03}));
  EXPECT_EQ(io::parse_numbers("7", -1, "--x").size(), 1u);
  EXPECT_EQ(io::parse_number("0.005", "--sigma"), 0.005);
  // Underflow reads as the nearest double (0 or a subnormal), overflow is an error.
  EXPECT_GE(io::parse_number("1e-400", "--x"), 0.0);
  EXPECT_LT(io::parse_number("1e-400", "--x"), 1e-300);
  EXPECT_THAT(input_error_of([] { io::parse_number("1e999", "--sigma"); }),
              HasSubstr("--sigma: value 1 ('1e999') is out of range"));
  EXPECT_THAT(input_error_of([] { io::parse_number("-1e999", "--sigma"); }),
              HasSubstr("is out of range"));
  EXPECT_THAT(input_error_of([] { io::parse_numbers("1,,2", -1, "--q"); }),
              HasSubstr("--q: value 2 ('') is not a number"));
  EXPECT_THAT(input_error_of([] { io::parse_numbers("1,2,nan", -1, "--q"); }),
              HasSubstr("--q: value 3 is not finite"));
  EXPECT_THAT(input_error_of([] { io::parse_numbers("1,2", 3, "--v"); }),
              HasSubstr("--v: expected 3 comma-separated numbers, got 2"));
  EXPECT_THAT(input_error_of([] { io::parse_number("1 ", "--x"); }), HasSubstr("not a number"));
}

TEST(Parse, Counts) {
  EXPECT_EQ(io::parse_count("0", 0, 10, "--n"), 0u);
  EXPECT_EQ(io::parse_count("10", 0, 10, "--n"), 10u);
  EXPECT_EQ(io::parse_count("18446744073709551615", 0, UINT64_MAX, "--seed"), UINT64_MAX);
  EXPECT_EQ(io::parse_count("007", 1, 10, "--n"), 7u);
  EXPECT_THAT(input_error_of([] { io::parse_count("18446744073709551616", 0, UINT64_MAX, "--s"); }),
              HasSubstr("--s: '18446744073709551616' is out of range (0..18446744073709551615)"));
  EXPECT_THAT(input_error_of([] { io::parse_count("11", 0, 10, "--n"); }),
              HasSubstr("--n: '11' is out of range (0..10)"));
  EXPECT_THAT(input_error_of([] { io::parse_count("0", 1, 10, "--n"); }),
              HasSubstr("--n: '0' is out of range (1..10)"));
  for (const char* bad : {"-1", "+3", "1e3", " 7", "7 ", "", "3.0", "0x10"})
    EXPECT_THAT(input_error_of([&] { io::parse_count(bad, 0, 100, "--n"); }),
                HasSubstr("--n: '" + std::string(bad) + "' is not a whole number (0..100)"))
        << bad;
}

TEST(Parse, PoseNormalisesAndRejectsZero) {
  const Pose p = io::parse_pose("1,2,3,0,0,0,2", "--pose");
  EXPECT_EQ(p.translation, Vec3(1, 2, 3));
  EXPECT_NEAR(p.rotation.z(), 1.0, 1e-15);
  EXPECT_THAT(input_error_of([] { io::parse_pose("1,2,3,0,0,0,0", "--pose"); }),
              HasSubstr("--pose: quaternion (qw, qx, qy, qz) is zero"));
}

TEST(OutputFile, MessagesSayWhyAndNothingIsLeft) {
  ScratchDir dir("io");
  EXPECT_THAT(input_error_of([&] { io::write_file_atomically(dir.file("no/x.json"), "{}"); }),
              HasSubstr("x.json: cannot open for writing: directory '" + dir.file("no") +
                        "' does not exist"));
  io::write_file_atomically(dir.file("f"), "a file");
  EXPECT_THAT(input_error_of([&] { io::write_file_atomically(dir.file("f/x.json"), "{}"); }),
              HasSubstr("directory '" + dir.file("f") + "' is not a directory"));
  std::filesystem::create_directory(dir.file("sub"));
  EXPECT_THAT(input_error_of([&] { io::write_file_atomically(dir.file("sub"), "{}"); }),
              HasSubstr("sub: cannot write: it is a directory"));
  EXPECT_THAT(input_error_of([&] { io::check_output_path(dir.file("sub") + "/"); }),
              HasSubstr("it is a directory"));
  io::check_output_path(dir.file("new.json"));  // fine, and writes nothing
  // Only the plain file and the directory exist: no temporary was left anywhere.
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    ++entries;
    EXPECT_TRUE(e.path().filename() == "f" || e.path().filename() == "sub") << e.path();
  }
  EXPECT_EQ(entries, 2);
  EXPECT_TRUE(std::filesystem::is_empty(dir.file("sub")));
}

TEST(CloudMessages, BinaryGarbageIsPrintedAsQuestionMarks) {
  // A header line of non-ASCII bytes must not put broken UTF-8 into the message.
  const std::string garbage = "VERSION 0.7\n\xC3\xA9\xFF\xFE junk\n";
  const std::string msg =
      input_error_of([&] { io::parse_point_cloud(garbage, io::CloudFormat::kPcd, "g.pcd"); });
  EXPECT_THAT(msg, HasSubstr("g.pcd: line 2: unknown header field '" + std::string(4, '?') + "'"));
}

}  // namespace
}  // namespace ugrasp
