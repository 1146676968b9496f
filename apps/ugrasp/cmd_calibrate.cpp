// `ugrasp calibrate`: stereo calibration from chessboard image pairs
// (include/ugrasp/vision/chessboard.hpp, docs/vision.md). Prints a JSON summary (stereo RMS,
// baseline, pairs used and rejected) and, with -o, writes the OpenCV FileStorage YAML/XML file.
//
// Bad input exits 2 naming the file or option (a missing or undecodable image, images of
// different sizes, a board found in fewer than 3 pairs, a bad --board or --square, an unknown
// output extension); nothing is written unless the calibration succeeded.
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/io/output_file.hpp"
#include "ugrasp/io/parse.hpp"
#include "ugrasp/vision/calibration.hpp"
#include "ugrasp/vision/chessboard.hpp"

namespace ugrasp::cli {
namespace {

struct CalibrateArgs {
  std::vector<std::string> left, right;
  std::string board, square, output;
};

int run_calibrate(const CalibrateArgs& a) {
  // Everything is checked before any image is read.
  vision::StereoCalibrationOptions o;
  o.board = vision::parse_board_size(a.board, "--board");
  o.board.square = io::parse_number(a.square, "--square");
  if (!(std::isfinite(o.board.square) && o.board.square > 0 && o.board.square < 10))
    throw InputError("--square", "must be a side length in metres, in (0, 10)");
  if (a.left.size() != a.right.size())
    throw InputError("--right", std::to_string(a.right.size()) + " images for " +
                                    std::to_string(a.left.size()) + " --left images");
  if (!a.output.empty()) {
    vision::calibration_format_from_path(a.output);
    io::check_output_path(a.output);
  }

  vision::StereoCalibrationResult r;
  try {
    r = vision::calibrate_stereo(a.left, a.right, o);
  } catch (const InputError& e) {
    // The library names the image set "images"; here that is the two options.
    const std::string msg = e.what();
    if (msg.rfind("images: ", 0) == 0) throw InputError("--left/--right", msg.substr(8));
    throw;
  }
  std::string text;
  if (!a.output.empty()) {
    text = vision::format_stereo_calibration(r.calibration,
                                             vision::calibration_format_from_path(a.output));
    io::write_file_atomically(a.output, text);
  }

  const vision::StereoCalibration& c = r.calibration;
  nlohmann::ordered_json j;
  j["format"] = "ugrasp.calibrate/1";
  j["board"] = {{"cols", o.board.cols}, {"rows", o.board.rows}, {"square", o.board.square}};
  j["image_width"] = c.image_width;
  j["image_height"] = c.image_height;
  j["rms"] = r.rms;
  j["rms_left"] = r.rms_left;
  j["rms_right"] = r.rms_right;
  j["baseline"] = c.baseline();
  j["T"] = {c.T.x(), c.T.y(), c.T.z()};
  j["pairs_used"] = r.pairs_used;
  j["pairs_rejected"] = static_cast<int>(r.pairs.size()) - r.pairs_used;
  j["views_left"] = r.views_left;
  j["views_right"] = r.views_right;
  nlohmann::ordered_json pairs = nlohmann::ordered_json::array();
  for (const vision::PairReport& p : r.pairs)
    pairs.push_back({{"left", p.left},
                     {"right", p.right},
                     {"left_found", p.left_found},
                     {"right_found", p.right_found},
                     {"used", p.used()}});
  j["pairs"] = pairs;
  j["output"] =
      a.output.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(a.output);
  std::cout << j.dump(2) << "\n";
  return 0;
}

CommandRegistration reg_calibrate(
    "calibrate",
    "Stereo calibration from chessboard pairs (OpenCV): prints the RMS and baseline as JSON, "
    "writes M1 D1 M2 D2 R T as OpenCV YAML/XML",
    [](CLI::App& app) -> RunFn {
      auto args = std::make_shared<CalibrateArgs>();
      app.add_option("--left", args->left, "Left images, one per pair")
          ->required()
          ->expected(1, -1);
      app.add_option("--right", args->right, "Right images, in the same order")
          ->required()
          ->expected(1, -1);
      app.add_option("--board", args->board, "Inner corners COLSxROWS, cols != rows (9x6)")
          ->required();
      app.add_option("--square", args->square, "Side of one square, m (e.g. 0.025)")->required();
      app.add_option("-o,--output", args->output,
                     "Calibration file: .yaml, .yml or .xml (OpenCV FileStorage)");
      return [args] { return run_calibrate(*args); };
    },
    10);

}  // namespace
}  // namespace ugrasp::cli
