// Chessboard detection and stereo calibration through OpenCV's calib3d.
#include "ugrasp/vision/chessboard.hpp"

#include <charconv>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "cv_bridge.hpp"
#include "ugrasp/core/error.hpp"

namespace ugrasp::vision {
namespace {

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

std::vector<cv::Point3f> board_points(const ChessboardSpec& b) {
  std::vector<cv::Point3f> p;
  p.reserve(static_cast<std::size_t>(b.cols * b.rows));
  for (int j = 0; j < b.rows; ++j)
    for (int i = 0; i < b.cols; ++i)
      p.emplace_back(static_cast<float>(i * b.square), static_cast<float>(j * b.square), 0.0f);
  return p;
}

std::vector<cv::Point2f> to_float(const std::vector<Vec2>& v) {
  std::vector<cv::Point2f> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    out[i] = {static_cast<float>(v[i].x()), static_cast<float>(v[i].y())};
  return out;
}

Mat3 to_mat3(const cv::Mat& m) {
  Mat3 out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m.at<double>(r, c);
  return out;
}

Eigen::VectorXd to_vector(const cv::Mat& m) {
  Eigen::VectorXd out(m.total());
  for (int i = 0; i < static_cast<int>(m.total()); ++i) out(i) = m.at<double>(i);
  return out;
}

}  // namespace

void validate_chessboard(const ChessboardSpec& b, const std::string& where) {
  if (b.cols < 2 || b.rows < 2 || b.cols > 1000 || b.rows > 1000)
    throw InputError(where, "the board needs 2 to 1000 inner corners per side, not " +
                                size_text(b.cols, b.rows));
  if (b.cols == b.rows)
    throw InputError(where, "a square grid (" + size_text(b.cols, b.rows) +
                                ") has no defined orientation; use a board with cols != rows");
  if (!(std::isfinite(b.square) && b.square > 0))
    throw InputError(where, "the square size must be a positive length in metres");
  if (b.subpix_half_window < 1 || b.subpix_half_window > 100)
    throw InputError(where, "subpix_half_window must be in [1, 100] pixels");
}

ChessboardSpec parse_board_size(const std::string& text, const std::string& where) {
  ChessboardSpec b;
  const auto x = text.find_first_of("xX");
  auto parse_int = [&](std::string_view s, int& out) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
  };
  const std::string_view sv(text);
  if (x == std::string::npos || !parse_int(sv.substr(0, x), b.cols) ||
      !parse_int(sv.substr(x + 1), b.rows))
    throw InputError(where, "expected COLSxROWS inner corners (e.g. 9x6), not '" + text + "'");
  validate_chessboard(b, where);
  return b;
}

std::vector<Vec2> find_chessboard(const GrayImageView& image, const ChessboardSpec& board) {
  detail::check_view(image, "chessboard image");
  validate_chessboard(board, "board");
  const cv::Mat m = detail::to_mat(image);
  std::vector<cv::Point2f> corners;
  const bool found =
      cv::findChessboardCorners(m, cv::Size(board.cols, board.rows), corners,
                                cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  if (!found) return {};
  cv::cornerSubPix(m, corners, cv::Size(board.subpix_half_window, board.subpix_half_window),
                   cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
  std::vector<Vec2> out(corners.size());
  for (std::size_t i = 0; i < corners.size(); ++i) out[i] = {corners[i].x, corners[i].y};
  return out;
}

StereoCalibrationResult calibrate_stereo(const std::vector<GrayImage>& left,
                                         const std::vector<GrayImage>& right,
                                         const std::vector<std::string>& labels_left,
                                         const std::vector<std::string>& labels_right,
                                         const StereoCalibrationOptions& options) {
  validate_chessboard(options.board, "board");
  if (options.min_pairs < 1) throw InputError("min_pairs", "must be >= 1");
  if (left.empty()) throw InputError("left images", "no image given");
  if (left.size() != right.size())
    throw InputError("right images", std::to_string(right.size()) + " right images for " +
                                         std::to_string(left.size()) + " left images");
  if (labels_left.size() != left.size() || labels_right.size() != right.size())
    throw InputError("labels", "one label per image is needed");
  const int w = left[0].width, h = left[0].height;
  for (std::size_t i = 0; i < left.size(); ++i) {
    for (const auto* img : {&left[i], &right[i]}) {
      const std::string& label = img == &left[i] ? labels_left[i] : labels_right[i];
      if (img->width != w || img->height != h)
        throw InputError(label, "the image is " + size_text(img->width, img->height) + ", but " +
                                    labels_left[0] + " is " + size_text(w, h));
    }
  }

  StereoCalibrationResult result;
  const std::vector<cv::Point3f> board = board_points(options.board);
  std::vector<std::vector<cv::Point3f>> obj_l, obj_r, obj_lr;
  std::vector<std::vector<cv::Point2f>> img_l, img_r, pair_l, pair_r;
  for (std::size_t i = 0; i < left.size(); ++i) {
    PairReport rep;
    rep.left = labels_left[i];
    rep.right = labels_right[i];
    const std::vector<Vec2> cl = find_chessboard(left[i].view(), options.board);
    const std::vector<Vec2> cr = find_chessboard(right[i].view(), options.board);
    rep.left_found = !cl.empty();
    rep.right_found = !cr.empty();
    if (rep.left_found) {
      obj_l.push_back(board);
      img_l.push_back(to_float(cl));
    }
    if (rep.right_found) {
      obj_r.push_back(board);
      img_r.push_back(to_float(cr));
    }
    if (rep.used()) {
      obj_lr.push_back(board);
      pair_l.push_back(img_l.back());
      pair_r.push_back(img_r.back());
    }
    result.pairs.push_back(rep);
  }
  result.pairs_used = static_cast<int>(pair_l.size());
  result.views_left = static_cast<int>(img_l.size());
  result.views_right = static_cast<int>(img_r.size());
  if (result.pairs_used < options.min_pairs)
    throw InputError("images", "a " + size_text(options.board.cols, options.board.rows) +
                                   " chessboard was found in both images of " +
                                   std::to_string(result.pairs_used) + " of " +
                                   std::to_string(left.size()) + " pairs (left in " +
                                   std::to_string(result.views_left) + ", right in " +
                                   std::to_string(result.views_right) + "); at least " +
                                   std::to_string(options.min_pairs) + " are needed");

  const cv::Size size(w, h);
  cv::Mat M1, D1, M2, D2, rv, tv;
  result.rms_left = cv::calibrateCamera(obj_l, img_l, size, M1, D1, rv, tv);
  result.rms_right = cv::calibrateCamera(obj_r, img_r, size, M2, D2, rv, tv);
  cv::Mat R, T, E, F;
  result.rms = cv::stereoCalibrate(obj_lr, pair_l, pair_r, M1, D1, M2, D2, size, R, T, E, F,
                                   cv::CALIB_FIX_INTRINSIC);
  StereoCalibration& c = result.calibration;
  c.M1 = to_mat3(M1);
  c.D1 = to_vector(D1);
  c.M2 = to_mat3(M2);
  c.D2 = to_vector(D2);
  c.R = to_mat3(R);
  c.T = Vec3(T.at<double>(0), T.at<double>(1), T.at<double>(2));
  c.image_width = w;
  c.image_height = h;
  validate_stereo_calibration(c, "calibration result");
  return result;
}

StereoCalibrationResult calibrate_stereo(const std::vector<std::string>& left_paths,
                                         const std::vector<std::string>& right_paths,
                                         const StereoCalibrationOptions& options) {
  if (left_paths.size() != right_paths.size())
    throw InputError("right images", std::to_string(right_paths.size()) + " right images for " +
                                         std::to_string(left_paths.size()) + " left images");
  std::vector<GrayImage> left, right;
  for (const std::string& p : left_paths) left.push_back(read_gray_image(p));
  for (const std::string& p : right_paths) right.push_back(read_gray_image(p));
  return calibrate_stereo(left, right, left_paths, right_paths, options);
}

}  // namespace ugrasp::vision
