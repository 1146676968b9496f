// Stereo calibration files: YAML/XML round trips bit for bit, and the strict reader names the
// file and the key for every kind of bad field (with the unmodified file accepted, so each
// rejection is caused by the one mutation).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "ugrasp/core/error.hpp"
#include "ugrasp/vision/calibration.hpp"

namespace ugrasp::vision {
namespace {

StereoCalibration sample() {
  StereoCalibration c;
  c.M1 << 532.79536563, 0, 342.45825163, 0, 532.91928339, 233.90060514, 0, 0, 1;
  c.D1.resize(5);
  c.D1 << -0.28093, 0.0253, 0.00121, -0.000135, 0.1623;
  c.M2 << 537.1, 0, 326.2, 0, 536.8, 250.3, 0, 0, 1;
  c.D2.resize(5);
  c.D2 << -0.2791, 0.0512, -0.0007, 0.0002, 0.0219;
  c.R = Eigen::AngleAxisd(0.0123, Vec3(0.1, 0.9, -0.2).normalized()).toRotationMatrix();
  c.T = Vec3(-0.0834, 0.00102, 0.00021);
  c.image_width = 640;
  c.image_height = 480;
  return c;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::path(testing::TempDir()) / name).string();
}

void expect_identical(const StereoCalibration& a, const StereoCalibration& b) {
  EXPECT_TRUE((a.M1.array() == b.M1.array()).all());
  EXPECT_TRUE((a.M2.array() == b.M2.array()).all());
  ASSERT_EQ(a.D1.size(), b.D1.size());
  ASSERT_EQ(a.D2.size(), b.D2.size());
  EXPECT_TRUE((a.D1.array() == b.D1.array()).all());
  EXPECT_TRUE((a.D2.array() == b.D2.array()).all());
  EXPECT_TRUE((a.R.array() == b.R.array()).all());
  EXPECT_TRUE((a.T.array() == b.T.array()).all());
  EXPECT_EQ(a.image_width, b.image_width);
  EXPECT_EQ(a.image_height, b.image_height);
}

// The message of the InputError `f` throws ("" when it does not throw).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CalibrationFile, RoundTripsYamlAndXmlBitForBit) {
  const StereoCalibration c = sample();
  for (const char* name : {"calib.yaml", "calib.yml", "calib.xml", "CALIB.XML"}) {
    const std::string path = temp_path(name);
    write_stereo_calibration(c, path);
    const StereoCalibration back = read_stereo_calibration(path);
    expect_identical(c, back);
    // Nothing else is left in the directory by the atomic write.
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp." + std::to_string(::getpid())));
  }
  EXPECT_NE(format_stereo_calibration(c, CalibrationFormat::kXml).find("<opencv_storage>"),
            std::string::npos);
  EXPECT_EQ(format_stereo_calibration(c, CalibrationFormat::kYaml).rfind("%YAML", 0), 0u);
  EXPECT_NEAR(c.baseline(), 0.08341, 1e-5);
}

TEST(CalibrationFile, ReadsOpenCvWrittenLayoutsAndFloatMatrices) {
  // A hand-written file in OpenCV's layout: T as a row, D with 4 and 8 coefficients, float
  // matrices, extra keys that are ignored.
  const std::string text =
      "%YAML:1.0\n---\n"
      "image_width: 640\nimage_height: 480\n"
      "M1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: f\n"
      "   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n"
      "D1: !!opencv-matrix\n   rows: 4\n   cols: 1\n   dt: d\n   data: [ -0.1, 0.01, 0., 0. ]\n"
      "M2: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
      "   data: [ 510., 0., 330., 0., 510., 250., 0., 0., 1. ]\n"
      "D2: !!opencv-matrix\n   rows: 1\n   cols: 8\n   dt: d\n"
      "   data: [ -0.1, 0.01, 0., 0., 0., 0., 0., 0. ]\n"
      "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
      "   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"
      "T: !!opencv-matrix\n   rows: 1\n   cols: 3\n   dt: d\n   data: [ -0.068, 0., 0. ]\n"
      "Q: !!opencv-matrix\n   rows: 1\n   cols: 1\n   dt: d\n   data: [ 1. ]\n";
  const StereoCalibration c = parse_stereo_calibration(text, "mem.yaml");
  EXPECT_EQ(c.D1.size(), 4);
  EXPECT_EQ(c.D2.size(), 8);
  EXPECT_DOUBLE_EQ(c.M1(0, 2), 320.0);
  EXPECT_DOUBLE_EQ(c.T.x(), -0.068);
  EXPECT_NEAR(c.right_centre_in_left().x(), 0.068, 1e-15);
}

TEST(CalibrationFile, StrictReaderNamesFileAndKey) {
  const std::string good = format_stereo_calibration(sample(), CalibrationFormat::kYaml);
  const std::string path = temp_path("strict.yaml");
  ASSERT_NO_THROW(parse_stereo_calibration(good, path));

  // Replaces the text of key `key`'s node (up to the next top-level key) with `node`.
  auto with_key = [&](const std::string& key, const std::string& node) {
    const std::size_t at = good.find("\n" + key + ":");
    EXPECT_NE(at, std::string::npos) << key;
    std::size_t end = at + 1;
    while (true) {
      end = good.find('\n', end);
      if (end == std::string::npos || end + 1 >= good.size() || good[end + 1] != ' ') break;
      ++end;
    }
    std::string s = good.substr(0, at + 1);
    if (!node.empty()) s += key + ": " + node;
    if (end != std::string::npos) s += good.substr(end + (node.empty() ? 1 : 0));
    return s;
  };
  auto matrix = [](int rows, int cols, const std::string& data) {
    return "!!opencv-matrix\n   rows: " + std::to_string(rows) +
           "\n   cols: " + std::to_string(cols) + "\n   dt: d\n   data: [ " + data + " ]";
  };
  struct Case {
    std::string key, text, expect;
  };
  const std::vector<Case> cases = {
      {"M1", with_key("M1", ""), "key M1: is missing"},
      {"D2", with_key("D2", ""), "key D2: is missing"},
      {"T", with_key("T", ""), "key T: is missing"},
      {"image_width", with_key("image_width", ""), "key image_width: is missing"},
      {"image_height", with_key("image_height", "\"480\""), "key image_height: must be an int"},
      {"image_width", with_key("image_width", "0"), "key image_width: must be in"},
      {"M2", with_key("M2", matrix(2, 3, "1,0,0,0,1,0")), "key M2: must be 3x3, not 2x3"},
      {"M1", with_key("M1", "12"), "key M1: is not an opencv-matrix"},
      {"M1", with_key("M1", matrix(3, 3, "500,0,320,0,500,240,0,0,2")),
       "key M1: is not a camera matrix"},
      {"M2", with_key("M2", matrix(3, 3, "-500,0,320,0,500,240,0,0,1")), "key M2: fx and fy"},
      {"M1", with_key("M1", matrix(3, 3, "500,0,.nan,0,500,240,0,0,1")),
       "key M1: has a non-finite value"},
      {"D1", with_key("D1", matrix(1, 6, "0,0,0,0,0,0")), "key D1: has 6 coefficients"},
      {"D1", with_key("D1", matrix(2, 5, "0,0,0,0,0,0,0,0,0,0")), "key D1: must be a 1xn"},
      {"D2", with_key("D2", matrix(1, 5, "0,0,.inf,0,0")), "key D2: has a non-finite value"},
      {"R", with_key("R", matrix(3, 3, "1,0,0,0,1,0,0,0,1.001")), "key R: is not a rotation"},
      {"R", with_key("R", matrix(3, 3, "1,0,0,0,1,0,0,0,-1")), "key R: is not a rotation"},
      {"R", with_key("R", matrix(3, 1, "1,0,0")), "key R: must be 3x3"},
      {"T", with_key("T", matrix(4, 1, "1,0,0,0")), "key T: must have 3 entries"},
      {"T", with_key("T", matrix(3, 1, "0,0,0")), "key T: is zero"},
      {"T", with_key("T", matrix(3, 1, "0,-.inf,0")), "key T: has a non-finite value"},
  };
  for (const Case& c : cases) {
    const std::string msg = error_of([&] { parse_stereo_calibration(c.text, path); });
    EXPECT_NE(msg.find(path + ": "), std::string::npos) << c.key << ": " << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.key << ": " << msg;
  }
  // The same through a file, and a file that is not FileStorage at all.
  {
    std::ofstream(path) << cases.front().text;
    const std::string msg = error_of([&] { read_stereo_calibration(path); });
    EXPECT_NE(msg.find(path + ": key M1: is missing"), std::string::npos) << msg;
  }
  {
    const std::string bad = temp_path("broken.yaml");
    std::ofstream(bad) << "%YAML:1.0\nM1: [ 1, 2\n";
    const std::string msg = error_of([&] { read_stereo_calibration(bad); });
    EXPECT_EQ(msg.rfind(bad + ": ", 0), 0u) << msg;
  }
  EXPECT_NE(error_of([&] {
              read_stereo_calibration(temp_path("absent.yaml"));
            }).find("absent.yaml: cannot read the calibration"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              write_stereo_calibration(sample(), temp_path("c.json"));
            }).find("unknown calibration format"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              write_stereo_calibration(sample(), temp_path("no/such/dir/c.yaml"));
            }).find("cannot write"),
            std::string::npos);
}

TEST(CalibrationFile, RotationToleranceIsTheDocumentedOne) {
  StereoCalibration c = sample();
  c.R = Mat3::Identity();
  c.R(0, 0) += 0.4 * kRotationTolerance;  // RᵀR − I ≈ 0.8 tol, det − 1 ≈ 0.4 tol: accepted
  EXPECT_NO_THROW(validate_stereo_calibration(c, "x"));
  c.R(0, 0) = 1 + 0.6 * kRotationTolerance;  // RᵀR − I ≈ 1.2 tol: rejected
  EXPECT_NE(error_of([&] { validate_stereo_calibration(c, "x"); }).find("key R"),
            std::string::npos);
}

}  // namespace
}  // namespace ugrasp::vision
