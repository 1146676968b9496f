// Real stereo images nobody here made: the chessboard pairs Debian's opencv-doc ships
// (left01..14.jpg / right01..14.jpg without 10, 640x480, 9x6 inner corners, 25 mm squares).
// Calibration, triangulation of the detected corners through the project's chain, and SIFT
// epipolar matching on one pair. Skipped when opencv-doc is not installed.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "ugrasp/vision/calibration.hpp"
#include "ugrasp/vision/chessboard.hpp"
#include "ugrasp/vision/stereo_matching.hpp"
#include "ugrasp/vision/triangulation.hpp"
#include "vision/opencv_samples.hpp"

namespace ugrasp::vision {
namespace {

using test::image;
using test::kData;
// Baseline measured by this calibration (all 13 pairs, 25 mm squares); the tests require 2 %.
constexpr double kMeasuredBaseline = 0.08319;
// The pair for the strict checks (every neighbour within 2 %, the SIFT statistics). The corner
// checks also run on all 13 pairs with the tolerances that hold on every one (docs/vision.md).
constexpr int kPair = 3;

std::vector<int> pair_ids() {
  std::vector<int> ids;
  for (int i = 1; i <= 14; ++i)
    if (i != 10) ids.push_back(i);
  return ids;
}

StereoCalibrationResult calibrate(double square) {
  std::vector<std::string> l, r;
  for (int i : pair_ids()) {
    l.push_back(image("left", i));
    r.push_back(image("right", i));
  }
  StereoCalibrationOptions o;
  o.board.square = square;
  return calibrate_stereo(l, r, o);
}

struct Plane {
  Vec3 normal, centre;
  double rms = 0;
};

Plane fit_plane(const std::vector<Vec3>& p) {
  Plane pl;
  pl.centre = Vec3::Zero();
  for (const Vec3& x : p) pl.centre += x;
  pl.centre /= static_cast<double>(p.size());
  Mat3 C = Mat3::Zero();
  for (const Vec3& x : p) C += (x - pl.centre) * (x - pl.centre).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> es(C);
  pl.normal = es.eigenvectors().col(0);
  pl.rms = std::sqrt(es.eigenvalues()(0) / static_cast<double>(p.size()));
  return pl;
}

// Distances between horizontal and vertical neighbours of a row-major cols x rows grid.
std::vector<double> neighbour_distances(const std::vector<Vec3>& p, int cols, int rows) {
  std::vector<double> d;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) {
      const Vec3& a = p[static_cast<std::size_t>(j * cols + i)];
      if (i + 1 < cols) d.push_back((p[static_cast<std::size_t>(j * cols + i + 1)] - a).norm());
      if (j + 1 < rows) d.push_back((p[static_cast<std::size_t>((j + 1) * cols + i)] - a).norm());
    }
  return d;
}

double worst_relative(const std::vector<double>& d, double expected) {
  double w = 0;
  for (double x : d) w = std::max(w, std::abs(x / expected - 1));
  return w;
}

class RealPairs : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(image("left", 1))) return;
    calib_ = new StereoCalibrationResult(calibrate(0.025));
  }
  static void TearDownTestSuite() {
    delete calib_;
    calib_ = nullptr;
  }
  void SetUp() override {
    if (!calib_) GTEST_SKIP() << "opencv-doc's sample images are not installed";
  }
  static StereoCalibrationResult* calib_;
};
StereoCalibrationResult* RealPairs::calib_ = nullptr;

TEST_F(RealPairs, CalibrationReachesSubPixelRmsAndTheBaseline) {
  const StereoCalibrationResult& r = *calib_;
  EXPECT_EQ(r.pairs_used, 13);
  EXPECT_EQ(r.views_left, 13);
  EXPECT_EQ(r.views_right, 13);
  EXPECT_LT(r.rms, 1.0);
  EXPECT_LT(r.rms_left, 1.0);
  EXPECT_LT(r.rms_right, 1.0);
  EXPECT_NEAR(r.calibration.baseline() / kMeasuredBaseline, 1.0, 0.02);
  // The right camera sits to the right of the left one (+x in the left frame).
  EXPECT_GT(r.calibration.right_centre_in_left().x(), 0.07);
  std::printf(
      "[ measured ] rms %.4f (left %.4f, right %.4f) px, baseline %.5f m, T = %.5f %.5f %.5f\n",
      r.rms, r.rms_left, r.rms_right, r.calibration.baseline(), r.calibration.T.x(),
      r.calibration.T.y(), r.calibration.T.z());
}

TEST_F(RealPairs, WrongSquareSizeScalesTheBaselineOutOfTolerance) {
  const StereoCalibrationResult wrong = calibrate(0.030);
  const double ratio = wrong.calibration.baseline() / calib_->calibration.baseline();
  EXPECT_NEAR(ratio, 1.2, 1e-3);
  EXPECT_GT(std::abs(wrong.calibration.baseline() / kMeasuredBaseline - 1), 0.02);
  EXPECT_NEAR(wrong.rms, calib_->rms, 1e-3);  // the pixels fit just as well
}

struct BoardTriangulation {
  std::vector<Vec2> left, right;
  Triangulation t;
};

BoardTriangulation triangulate_board(const StereoCalibration& c, int pair) {
  const ChessboardSpec board;
  BoardTriangulation b;
  const GrayImage l = read_gray_image(image("left", pair)),
                  r = read_gray_image(image("right", pair));
  b.left = find_chessboard(l.view(), board);
  b.right = find_chessboard(r.view(), board);
  b.t = triangulate(c, b.left, b.right);
  return b;
}

TEST_F(RealPairs, TriangulatedCornersLieOnAPlaneOneSquareApart) {
  const ChessboardSpec board;
  std::vector<double> all;
  for (int pair : pair_ids()) {
    const BoardTriangulation b = triangulate_board(calib_->calibration, pair);
    ASSERT_EQ(b.left.size(), 54u) << pair;
    ASSERT_EQ(b.right.size(), 54u) << pair;
    ASSERT_EQ(b.t.points.size(), 54u) << pair;  // none rejected at 1 px
    const Plane pl = fit_plane(b.t.points);
    const std::vector<double> d = neighbour_distances(b.t.points, board.cols, board.rows);
    ASSERT_EQ(d.size(), 93u);
    double mean = 0;
    for (double x : d) mean += x;
    mean /= static_cast<double>(d.size());
    const double worst = worst_relative(d, 0.025);
    const double worst_err =
        *std::max_element(b.t.reprojection_error.begin(), b.t.reprojection_error.end());
    std::printf(
        "[ measured ] pair %02d corners: plane RMS %.3f mm, neighbours mean %.3f mm, "
        "worst %.2f %%, reprojection max %.3f px, depth %.3f m\n",
        pair, 1e3 * pl.rms, 1e3 * mean, 100 * worst, worst_err, pl.centre.z());
    EXPECT_LT(pl.rms, 0.001) << pair;
    EXPECT_NEAR(mean, 0.025, 0.025 * 0.005) << pair;
    EXPECT_LT(worst, 0.05) << pair;
    EXPECT_LT(worst_err, 0.5) << pair;
    if (pair == kPair) {
      EXPECT_LT(worst, 0.02);
    }
    for (double x : d) all.push_back(std::abs(x / 0.025 - 1));
  }
  std::sort(all.begin(), all.end());
  const double p95 = all[static_cast<std::size_t>(0.95 * static_cast<double>(all.size()))];
  std::printf(
      "[ measured ] %zu neighbours over 13 pairs: median %.2f %%, 95th percentile %.2f %%, "
      "max %.2f %%\n",
      all.size(), 100 * all[all.size() / 2], 100 * p95, 100 * all.back());
  EXPECT_LT(p95, 0.02);

  // Mutations the checks catch: the 30 mm calibration puts neighbours 30 mm apart; the right
  // corners in reverse order are no stereo pairs and fail the reprojection test.
  const StereoCalibrationResult wrong = calibrate(0.030);
  const BoardTriangulation bw = triangulate_board(wrong.calibration, kPair);
  ASSERT_EQ(bw.t.points.size(), 54u);
  EXPECT_GT(worst_relative(neighbour_distances(bw.t.points, board.cols, board.rows), 0.025), 0.1);
  const BoardTriangulation good = triangulate_board(calib_->calibration, kPair);
  std::vector<Vec2> reversed(good.right.rbegin(), good.right.rend());
  const Triangulation tr = triangulate(calib_->calibration, good.left, reversed);
  EXPECT_LT(tr.points.size(), 5u);
  EXPECT_GT(tr.rejected_reprojection + tr.rejected_depth, 49u);
}

// Inside the convex quadrilateral q (either orientation).
bool inside(const std::vector<Vec2>& q, const Vec2& p) {
  int sign = 0;
  for (std::size_t k = 0; k < q.size(); ++k) {
    const Vec2 a = q[k], b = q[(k + 1) % q.size()];
    const double cr = (b - a).x() * (p - a).y() - (b - a).y() * (p - a).x();
    const int s = cr > 0 ? 1 : -1;
    if (sign == 0) sign = s;
    if (s != sign) return false;
  }
  return true;
}

TEST_F(RealPairs, SiftMatchesOnTheEpipolarLinesLieOnTheBoard) {
  const StereoCalibration& c = calib_->calibration;
  const BoardTriangulation b = triangulate_board(c, kPair);
  ASSERT_EQ(b.t.points.size(), 54u);
  const Plane pl = fit_plane(b.t.points);
  // The quadrilateral of the outer inner corners: features inside it are on the board.
  const std::vector<Vec2> quad = {b.left[0], b.left[8], b.left[53], b.left[45]};

  struct Stats {
    std::size_t points = 0, near = 0, on_board = 0, on_board_near = 0;
  };
  auto stats = [&](const StereoMatchResult& m) {
    Stats s;
    s.points = m.triangulation.points.size();
    for (std::size_t k = 0; k < s.points; ++k) {
      const bool near = std::abs(pl.normal.dot(m.triangulation.points[k] - pl.centre)) < 0.005;
      s.near += near;
      if (inside(quad, m.matches[m.triangulation.index[k]].left)) {
        ++s.on_board;
        s.on_board_near += near;
      }
    }
    return s;
  };
  auto frac = [](std::size_t num, std::size_t den) {
    return den == 0 ? 0.0 : static_cast<double>(num) / static_cast<double>(den);
  };

  StereoMatchOptions paper;  // the paper's rule alone: nearest descriptor on the epipolar band
  paper.left_right_check = false;
  paper.max_scale_ratio = 0;
  paper.chance_quantile = 0;
  const StereoMatchResult m = match_stereo(image("left", kPair), image("right", kPair), c, paper);
  const Stats s = stats(m);
  std::printf(
      "[ measured ] pair %02d SIFT: %zu / %zu features, %zu left features matched on the "
      "epipolar band, %zu points (%zu behind/far, %zu reprojection); %.1f %% of all and "
      "%.1f %% of the %zu on the board within 5 mm of the board plane\n",
      kPair, m.keypoints_left.size(), m.keypoints_right.size(), m.matches.size(), s.points,
      m.triangulation.rejected_depth, m.triangulation.rejected_reprojection,
      100 * frac(s.near, s.points), 100 * frac(s.on_board_near, s.on_board), s.on_board);
  for (const StereoMatch& x : m.matches) EXPECT_LE(x.epipolar_distance, 1.5);
  EXPECT_EQ(m.matches.size(), m.left_with_candidates);  // no ratio or left-right test
  EXPECT_GT(frac(m.matches.size(), m.keypoints_left.size()), 0.9);
  EXPECT_GT(s.on_board, 50u);
  EXPECT_GT(frac(s.on_board_near, s.on_board), 0.6);

  // The optional tests trade matches for precision on the board.
  StereoMatchOptions strict;
  strict.ratio = 0.8;
  strict.left_right_check = true;
  const StereoMatchResult ms = match_stereo(image("left", kPair), image("right", kPair), c, strict);
  const Stats ss = stats(ms);
  std::printf(
      "[ measured ] with ratio 0.8 and the left-right check: %zu matches (%zu by the ratio, "
      "%zu by the check removed), %zu points, %.1f %% of the %zu on the board near the "
      "plane\n",
      ms.matches.size(), ms.rejected_ratio, ms.rejected_left_right, ss.points,
      100 * frac(ss.on_board_near, ss.on_board), ss.on_board);
  EXPECT_LT(ms.matches.size(), m.matches.size() / 2);
  EXPECT_GT(frac(ss.on_board_near, ss.on_board), 0.8);
  EXPECT_GT(frac(ss.on_board_near, ss.on_board), frac(s.on_board_near, s.on_board));

  // The defaults (the scale test and the left-right check), and with the optional a-contrario
  // test, on real images.
  const StereoMatchResult md = match_stereo(image("left", kPair), image("right", kPair), c);
  StereoMatchOptions chance;
  chance.chance_quantile = 0.05;
  const StereoMatchResult mc = match_stereo(image("left", kPair), image("right", kPair), c, chance);
  const Stats sd = stats(md), sc = stats(mc);
  std::printf(
      "[ measured ] defaults: %zu matches (%zu by the check removed), %zu points, %.1f %% of the "
      "%zu on the board near the plane; with the a-contrario test (%zu removed): %zu points, "
      "%.1f %% of the %zu on the board\n",
      md.matches.size(), md.rejected_left_right, sd.points,
      100 * frac(sd.on_board_near, sd.on_board), sd.on_board, mc.rejected_chance, sc.points,
      100 * frac(sc.on_board_near, sc.on_board), sc.on_board);
  EXPECT_GT(sd.on_board, 30u);
  EXPECT_GT(frac(sd.on_board_near, sd.on_board), 0.8);
  EXPECT_GT(mc.rejected_chance, 0u);
  EXPECT_GT(frac(sc.on_board_near, sc.on_board), 0.8);

  // Mutation: a calibration rotated by 1 degree about the baseline moves every epipolar line by
  // ~9 px, so the band holds wrong candidates and few points land on the board.
  StereoCalibration tilted = c;
  tilted.R = Eigen::AngleAxisd(kPi / 180, c.T.normalized()).toRotationMatrix() * c.R;
  const Stats st = stats(match_stereo(image("left", kPair), image("right", kPair), tilted, paper));
  EXPECT_LT(frac(st.on_board_near, st.on_board), 0.5 * frac(s.on_board_near, s.on_board));
}

}  // namespace
}  // namespace ugrasp::vision
