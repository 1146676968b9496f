// `ugrasp calibrate` through the binary on opencv-doc's real chessboard pairs: the JSON summary,
// the written file agreeing with it, a pair without a board reported as rejected, and every bad
// input exiting 2 with a message naming the file or option and no output file.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/cli_run.hpp"
#include "ugrasp/vision/calibration.hpp"
#include "ugrasp/vision/image.hpp"
#include "vision/opencv_samples.hpp"

namespace ugrasp::vision {
namespace {

namespace fs = std::filesystem;
using ugrasp::test::run_cli;

using test::image;
using test::kData;

// "--left L... --right R..." for the given pair numbers.
std::string pair_args(const std::vector<int>& ids) {
  std::string l = " --left", r = " --right";
  for (int i : ids) {
    l += " '" + image("left", i) + "'";
    r += " '" + image("right", i) + "'";
  }
  return l + r;
}

class CliCalibrate : public testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(image("left", 1))) GTEST_SKIP() << "opencv-doc's images are not installed";
    dir_ = fs::path(testing::TempDir()) / ("ugrasp_calibrate_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::size_t files_in_dir() const {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++n;
    return n;
  }
  // A 640x480 image with no chessboard (uniform grey), written through the library.
  std::string blank(const std::string& name) const {
    GrayImage g;
    g.width = 640;
    g.height = 480;
    g.pixels.assign(640 * 480, 128);
    const std::string p = (dir_ / name).string();
    write_gray_png(p, g.view());
    return p;
  }
  fs::path dir_;
};

TEST_F(CliCalibrate, AllPairsWriteTheFileThatTheJsonDescribes) {
  std::vector<int> ids;
  for (int i = 1; i <= 14; ++i)
    if (i != 10) ids.push_back(i);
  const std::string out = (dir_ / "calib.yaml").string();
  const auto r =
      run_cli("calibrate" + pair_args(ids) + " --board 9x6 --square 0.025 -o '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "ugrasp.calibrate/1");
  EXPECT_LT(j["rms"].get<double>(), 1.0);
  EXPECT_NEAR(j["baseline"].get<double>(), 0.08319, 0.02 * 0.08319);
  EXPECT_EQ(j["pairs_used"], 13);
  EXPECT_EQ(j["pairs_rejected"], 0);
  EXPECT_EQ(j["pairs"].size(), 13u);
  const StereoCalibration c = read_stereo_calibration(out);
  EXPECT_DOUBLE_EQ(c.baseline(), j["baseline"].get<double>());
  EXPECT_DOUBLE_EQ(c.T.x(), j["T"][0].get<double>());
  EXPECT_EQ(c.image_width, 640);
  EXPECT_EQ(c.image_height, 480);
  EXPECT_EQ(files_in_dir(), 1u);
}

TEST_F(CliCalibrate, PairWithoutBoardIsRejectedAndXmlIsWritten) {
  const std::string out = (dir_ / "calib.xml").string();
  const std::string b = blank("blank.png");
  const auto r = run_cli("calibrate --left '" + image("left", 1) + "' '" + image("left", 3) +
                         "' '" + b + "' '" + image("left", 4) + "' --right '" + image("right", 1) +
                         "' '" + image("right", 3) + "' '" + image("right", 5) + "' '" +
                         image("right", 4) + "' --board 9x6 --square 0.025 -o '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["pairs_used"], 3);
  EXPECT_EQ(j["pairs_rejected"], 1);
  EXPECT_EQ(j["views_left"], 3);
  EXPECT_EQ(j["views_right"], 4);  // right05 still helps the right intrinsics
  EXPECT_FALSE(j["pairs"][2]["left_found"].get<bool>());
  EXPECT_TRUE(j["pairs"][2]["right_found"].get<bool>());
  EXPECT_FALSE(j["pairs"][2]["used"].get<bool>());
  EXPECT_NO_THROW(read_stereo_calibration(out));
}

TEST_F(CliCalibrate, WrongSquareScalesTheBaseline) {
  const std::vector<int> ids = {1, 3, 4, 6};
  const auto a = run_cli("calibrate" + pair_args(ids) + " --board 9x6 --square 0.025");
  const auto b = run_cli("calibrate" + pair_args(ids) + " --board 9x6 --square 0.05");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  const double ba = nlohmann::json::parse(a.out)["baseline"],
               bb = nlohmann::json::parse(b.out)["baseline"];
  EXPECT_NEAR(bb / ba, 2.0, 1e-3);
}

TEST_F(CliCalibrate, BadInputExits2NamingTheCulpritAndWritesNothing) {
  const std::string out = (dir_ / "calib.yaml").string();
  const std::string b1 = blank("b1.png"), b2 = blank("b2.png"), b3 = blank("b3.png");
  const std::string good = pair_args({1, 3, 4});
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"--left '" + image("left", 1) + "' '" + kData + "left99.jpg' '" + image("left", 4) +
           "' --right '" + image("right", 1) + "' '" + image("right", 3) + "' '" +
           image("right", 4) + "' --board 9x6 --square 0.025",
       "left99.jpg: cannot read the image"},
      {"--left '" + image("left", 1) + "' '" + kData + "left.jpg' '" + image("left", 4) +
           "' --right '" + image("right", 1) + "' '" + image("right", 3) + "' '" +
           image("right", 4) + "' --board 9x6 --square 0.025",
       "left.jpg: the image is 612x459"},
      {"--left '" + b1 + "' '" + b2 + "' '" + b3 + "' --right '" + b1 + "' '" + b2 + "' '" + b3 +
           "' --board 9x6 --square 0.025",
       "--left/--right: a 9x6 chessboard was found in both images of 0 of 3 pairs"},
      {pair_args({1, 3}) + " --board 9x6 --square 0.025", "of 2 of 2 pairs"},
      {good + " --board 9 --square 0.025", "--board: expected COLSxROWS"},
      {good + " --board 9x --square 0.025", "--board: expected COLSxROWS"},
      {good + " --board 9x6x2 --square 0.025", "--board: expected COLSxROWS"},
      {good + " --board 1x6 --square 0.025", "--board: the board needs 2 to 1000"},
      {good + " --board 7x7 --square 0.025", "--board: a square grid"},
      {good + " --board 9x6 --square -0.025", "--square: must be a side length"},
      {good + " --board 9x6 --square abc", "--square"},
      {"--left '" + image("left", 1) + "' '" + image("left", 3) + "' --right '" +
           image("right", 1) + "' --board 9x6 --square 0.025",
       "--right: 1 images for 2 --left images"},
  };
  for (const Case& c : cases) {
    const auto r = run_cli("calibrate " + c.args + " -o '" + out + "'");
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // Output paths: unknown extension, missing directory.
  const auto e1 = run_cli("calibrate" + good + " --board 9x6 --square 0.025 -o '" +
                          (dir_ / "c.json").string() + "'");
  EXPECT_EQ(e1.code, 2);
  EXPECT_NE(e1.err.find("c.json: unknown calibration format"), std::string::npos) << e1.err;
  const auto e2 = run_cli("calibrate" + good + " --board 9x6 --square 0.025 -o '" +
                          (dir_ / "no" / "c.yaml").string() + "'");
  EXPECT_EQ(e2.code, 2);
  EXPECT_EQ(files_in_dir(), 3u);  // the three blank images only
  // The same good arguments succeed (so each failure above is the mutation's).
  const auto ok = run_cli("calibrate" + good + " --board 9x6 --square 0.025 -o '" + out + "'");
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(out));
}

}  // namespace
}  // namespace ugrasp::vision
