// Stereo calibration files (OpenCV FileStorage YAML/XML), validation, F and undistortion.
#include "ugrasp/vision/calibration.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <sstream>
#include <stdexcept>

#include "cv_bridge.hpp"
#include "ugrasp/core/error.hpp"

namespace ugrasp::vision {
namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return ext;
}

bool valid_distortion_size(Eigen::Index n) {
  return n == 4 || n == 5 || n == 8 || n == 12 || n == 14;
}

std::string key_error(const std::string& key, const std::string& what) {
  return "key " + key + ": " + what;
}

void check_camera_matrix(const Mat3& M, const std::string& key, const std::string& where) {
  if (!M.allFinite()) throw InputError(where, key_error(key, "has a non-finite value"));
  if (!(M(0, 0) > 0 && M(1, 1) > 0))
    throw InputError(where, key_error(key, "fx and fy (entries (0,0) and (1,1)) must be > 0"));
  if (M(1, 0) != 0 || M(2, 0) != 0 || M(2, 1) != 0 || M(2, 2) != 1)
    throw InputError(where, key_error(key, "is not a camera matrix [fx s cx; 0 fy cy; 0 0 1]"));
}

void check_distortion(const Eigen::VectorXd& D, const std::string& key, const std::string& where) {
  if (!valid_distortion_size(D.size()))
    throw InputError(where, key_error(key, "has " + std::to_string(D.size()) +
                                               " coefficients; OpenCV takes 4, 5, 8, 12 or 14"));
  if (!D.allFinite()) throw InputError(where, key_error(key, "has a non-finite value"));
}

// A matrix node: opencv-matrix of any numeric type, converted to CV_64F, one channel.
cv::Mat read_matrix(const cv::FileStorage& fs, const std::string& key, const std::string& where) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone()) throw InputError(where, key_error(key, "is missing"));
  if (!node.isMap() || node["data"].empty())
    throw InputError(where, key_error(key, "is not an opencv-matrix (rows, cols, dt, data)"));
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception& e) {
    throw InputError(where, key_error(key, "is not a readable opencv-matrix: " + e.err));
  }
  if (m.empty()) throw InputError(where, key_error(key, "is an empty matrix"));
  if (m.channels() != 1)
    throw InputError(where,
                     key_error(key, "must have one channel, not " + std::to_string(m.channels())));
  m.convertTo(m, CV_64F);
  return m;
}

std::string size_text(const cv::Mat& m) {
  return std::to_string(m.rows) + "x" + std::to_string(m.cols);
}

Mat3 read_mat3(const cv::FileStorage& fs, const std::string& key, const std::string& where) {
  const cv::Mat m = read_matrix(fs, key, where);
  if (m.rows != 3 || m.cols != 3)
    throw InputError(where, key_error(key, "must be 3x3, not " + size_text(m)));
  Mat3 out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m.at<double>(r, c);
  if (!out.allFinite()) throw InputError(where, key_error(key, "has a non-finite value"));
  return out;
}

Eigen::VectorXd read_vector(const cv::FileStorage& fs, const std::string& key,
                            const std::string& where) {
  const cv::Mat m = read_matrix(fs, key, where);
  if (m.rows != 1 && m.cols != 1)
    throw InputError(where, key_error(key, "must be a 1xn or nx1 matrix, not " + size_text(m)));
  Eigen::VectorXd out(m.rows * m.cols);
  for (int i = 0; i < m.rows * m.cols; ++i)
    out(i) = m.at<double>(m.rows == 1 ? 0 : i, m.rows == 1 ? i : 0);
  if (!out.allFinite()) throw InputError(where, key_error(key, "has a non-finite value"));
  return out;
}

int read_size(const cv::FileStorage& fs, const std::string& key, const std::string& where) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone()) throw InputError(where, key_error(key, "is missing"));
  if (!node.isInt()) throw InputError(where, key_error(key, "must be an integer (pixels)"));
  return static_cast<int>(node);
}

StereoCalibration read_from(const cv::FileStorage& fs, const std::string& where) {
  StereoCalibration c;
  c.M1 = read_mat3(fs, "M1", where);
  c.D1 = read_vector(fs, "D1", where);
  c.M2 = read_mat3(fs, "M2", where);
  c.D2 = read_vector(fs, "D2", where);
  c.R = read_mat3(fs, "R", where);
  const Eigen::VectorXd t = read_vector(fs, "T", where);
  if (t.size() != 3)
    throw InputError(where, key_error("T", "must have 3 entries, not " + std::to_string(t.size())));
  c.T = t;
  c.image_width = read_size(fs, "image_width", where);
  c.image_height = read_size(fs, "image_height", where);
  validate_stereo_calibration(c, where);
  return c;
}

cv::Mat distortion_row(const Eigen::VectorXd& d) { return detail::to_cv(d.transpose()); }

}  // namespace

CalibrationFormat calibration_format_from_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".yaml" || ext == ".yml") return CalibrationFormat::kYaml;
  if (ext == ".xml") return CalibrationFormat::kXml;
  throw InputError(path, "unknown calibration format '" + ext + "' (use .yaml, .yml or .xml)");
}

void validate_stereo_calibration(const StereoCalibration& c, const std::string& where) {
  check_camera_matrix(c.M1, "M1", where);
  check_distortion(c.D1, "D1", where);
  check_camera_matrix(c.M2, "M2", where);
  check_distortion(c.D2, "D2", where);
  if (!c.R.allFinite()) throw InputError(where, key_error("R", "has a non-finite value"));
  const double ortho = (c.R.transpose() * c.R - Mat3::Identity()).cwiseAbs().maxCoeff();
  const double det = c.R.determinant();
  if (!(ortho <= kRotationTolerance) || !(std::abs(det - 1) <= kRotationTolerance)) {
    std::ostringstream s;
    s << "is not a rotation (max |R^T R - I| = " << ortho << ", det = " << det << "; tolerance "
      << kRotationTolerance << ")";
    throw InputError(where, key_error("R", s.str()));
  }
  if (!c.T.allFinite()) throw InputError(where, key_error("T", "has a non-finite value"));
  if (!(c.T.norm() > 0)) throw InputError(where, key_error("T", "is zero (no baseline)"));
  if (c.image_width <= 0 || c.image_width > 100000)
    throw InputError(where, key_error("image_width", "must be in [1, 100000] pixels"));
  if (c.image_height <= 0 || c.image_height > 100000)
    throw InputError(where, key_error("image_height", "must be in [1, 100000] pixels"));
}

namespace {
// A storage that opened can still be malformed further on: OpenCV throws cv::Exception from
// FileStorage::operator[] (found by fuzzing, tests/fuzz/corpus/fuzz_calibration/crash-*).
StereoCalibration read_checked(const cv::FileStorage& fs, const std::string& where) {
  try {
    return read_from(fs, where);
  } catch (const InputError&) {
    throw;
  } catch (const cv::Exception& e) {
    throw InputError(where, "malformed OpenCV FileStorage: " + e.err);
  } catch (const std::exception& e) {  // e.g. std::length_error from inside OpenCV's parser
    throw InputError(where, std::string("malformed OpenCV FileStorage: ") + e.what());
  }
}
}  // namespace

StereoCalibration read_stereo_calibration(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(
        path, std::string("cannot read the calibration: ") +
                  (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ))
      throw InputError(path, "cannot open the calibration file");
  } catch (const cv::Exception& e) {
    throw InputError(path, "not an OpenCV FileStorage YAML/XML file: " + e.err);
  } catch (const std::length_error& e) {  // found by fuzzing: OpenCV's parser sized a string
    throw InputError(path, std::string("not an OpenCV FileStorage YAML/XML file: ") + e.what());
  }
  return read_checked(fs, path);
}

StereoCalibration parse_stereo_calibration(const std::string& text, const std::string& where) {
  cv::FileStorage fs;
  try {
    if (!fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY))
      throw InputError(where, "cannot parse the calibration");
  } catch (const cv::Exception& e) {
    throw InputError(where, "not an OpenCV FileStorage YAML/XML text: " + e.err);
  } catch (const std::length_error& e) {  // found by fuzzing: OpenCV's parser sized a string
    throw InputError(where, std::string("not an OpenCV FileStorage YAML/XML text: ") + e.what());
  }
  return read_checked(fs, where);
}

std::string format_stereo_calibration(const StereoCalibration& c, CalibrationFormat format) {
  validate_stereo_calibration(c, "calibration");
  cv::FileStorage fs(format == CalibrationFormat::kXml ? ".xml" : ".yaml",
                     cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs.writeComment(
      "Stereo calibration (ugrasp): X_right = R * X_left + T (metres), as cv::stereoCalibrate");
  fs << "image_width" << c.image_width;
  fs << "image_height" << c.image_height;
  fs << "M1" << detail::to_cv(c.M1);
  fs << "D1" << distortion_row(c.D1);
  fs << "M2" << detail::to_cv(c.M2);
  fs << "D2" << distortion_row(c.D2);
  fs << "R" << detail::to_cv(c.R);
  fs << "T" << detail::to_cv(c.T);
  return fs.releaseAndGetString();
}

void write_stereo_calibration(const StereoCalibration& c, const std::string& path) {
  const std::string text = format_stereo_calibration(c, calibration_format_from_path(path));
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path, "cannot write the calibration (is the directory there?)");
    out << text;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw InputError(path, "cannot write the calibration");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw InputError(path, "cannot write the calibration: " + ec.message());
  }
}

Mat3 fundamental_matrix(const StereoCalibration& c) {
  Mat3 tx;
  tx << 0, -c.T.z(), c.T.y(), c.T.z(), 0, -c.T.x(), -c.T.y(), c.T.x(), 0;
  return c.M2.inverse().transpose() * tx * c.R * c.M1.inverse();
}

std::vector<Vec2> undistort_pixels(const StereoCalibration& c, Camera camera,
                                   const std::vector<Vec2>& pixels) {
  if (pixels.empty()) return {};
  const Mat3& M = camera == Camera::kLeft ? c.M1 : c.M2;
  const Eigen::VectorXd& D = camera == Camera::kLeft ? c.D1 : c.D2;
  const cv::Mat Mcv = detail::to_cv(M);
  std::vector<cv::Point2d> out;
  cv::undistortPoints(
      detail::to_cv(pixels), out, Mcv, distortion_row(D), cv::noArray(), Mcv,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-10));
  std::vector<Vec2> result(out.size());
  for (std::size_t i = 0; i < out.size(); ++i) result[i] = {out[i].x, out[i].y};
  return result;
}

}  // namespace ugrasp::vision
