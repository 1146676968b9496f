// `ugrasp cloud`: the object's point cloud from the scene's recorded stereo pair (paper §5.1;
// include/ugrasp/vision/stereo_cloud.hpp, docs/vision.md). Prints JSON (ugrasp.cloud/1): the
// counts after each stage, the left camera pose and viewpoint, the rectangles, per-stage timings;
// with -o writes the cloud in the world frame with the viewpoint recorded in it (PLY comment or
// PCD VIEWPOINT), so `ugrasp estimate --cloud` needs no --viewpoint.
//
// Exit 2 (nothing written): a bad option, a missing or undecodable image, images of different
// sizes or not of the calibration's size, a calibration key missing or invalid, an ROI leaving
// the image, a head_joints count that does not fit the eye chain. Exit 3 when no feature, no
// match or no point survives: the JSON is printed, the cloud is not written (--debug images are,
// to see why).
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/io/json.hpp"
#include "ugrasp/io/output_file.hpp"
#include "ugrasp/io/parse.hpp"
#include "ugrasp/io/point_cloud.hpp"
#include "ugrasp/io/scene_file.hpp"
#include "ugrasp/vision/stereo_cloud.hpp"

namespace ugrasp::cli {
namespace {

struct CloudArgs {
  std::string scene, output, debug, features = "sift", ratio;
  bool no_segmentation = false, no_left_right_check = false;
};

nlohmann::ordered_json rect_json(const vision::PixelRect& r) {
  return {r.x, r.y, r.width, r.height};
}

nlohmann::ordered_json segmentation_json(const vision::Segmentation& s) {
  return {{"roi", rect_json(s.roi)},
          {"grabcut_pixels", s.grabcut_pixels},
          {"dropped_pixels", s.dropped_pixels},
          {"object_pixels", s.object_pixels},
          {"components_kept", s.components_kept},
          {"components_dropped", s.components_dropped}};
}

int run_cloud(const CloudArgs& a) {
  // Every option and input is checked before anything is written.
  vision::StereoCloudOptions o;
  o.segmentation = !a.no_segmentation;
  o.matching.features = vision::parse_feature_type(a.features, "--features");
  if (!a.ratio.empty()) {
    o.matching.ratio = io::parse_number(a.ratio, "--ratio");
    if (!(o.matching.ratio > 0.0 && o.matching.ratio <= 1.0))
      throw InputError("--ratio", "must be in (0, 1] (got " + a.ratio + ")");
  }
  o.matching.left_right_check = !a.no_left_right_check;
  if (!a.output.empty()) {
    io::cloud_format_from_path(a.output);
    io::check_output_path(a.output);
  }
  namespace fs = std::filesystem;
  if (!a.debug.empty()) {
    std::error_code ec;
    if (fs::exists(a.debug, ec) && !fs::is_directory(a.debug, ec))
      throw InputError("--debug", a.debug + " exists and is not a directory");
  }
  const io::Scene scene = io::load_scene_file(a.scene);
  const vision::StereoInput input = vision::load_stereo_input(scene);
  const vision::StereoCloudResult r = vision::stereo_cloud(input, o);

  std::vector<std::string> debug_files;
  if (!a.debug.empty()) {
    std::error_code ec;
    fs::create_directories(a.debug, ec);
    if (ec) throw InputError("--debug", "cannot create the directory " + a.debug);
    debug_files = vision::write_stereo_debug_images(a.debug, input, r);
  }

  const vision::StereoCloudCounts& c = r.counts;
  const bool ok = c.points > 0;
  if (ok && !a.output.empty()) io::write_point_cloud(a.output, r.cloud);

  nlohmann::ordered_json j;
  j["format"] = "ugrasp.cloud/1";
  j["scene"] = a.scene;
  j["features_type"] = vision::feature_type_name(o.matching.features);
  j["segmentation"] = o.segmentation;
  j["frame"] = "world";
  j["left_camera"] = io::pose_to_json(r.left_camera);
  j["viewpoint"] = io::vec_to_json(r.left_camera.translation);
  if (r.left_segmentation) {
    j["left_segmentation"] = segmentation_json(*r.left_segmentation);
    j["right_segmentation"] = segmentation_json(*r.right_segmentation);
  }
  j["counts"] = {{"features_left", c.features_left},
                 {"features_right", c.features_right},
                 {"rejected_scale_pairs", c.rejected_scale_pairs},
                 {"rejected_scale", c.rejected_scale},
                 {"left_with_candidates", c.left_with_candidates},
                 {"rejected_ratio", c.rejected_ratio},
                 {"rejected_chance", c.rejected_chance},
                 {"rejected_left_right", c.rejected_left_right},
                 {"matches", c.matches},
                 {"rejected_depth", c.rejected_depth},
                 {"rejected_reprojection", c.rejected_reprojection},
                 {"rejected_support", c.rejected_support},
                 {"points", c.points}};
  j["timings"] = {{"segmentation", r.timings.segmentation},
                  {"features", r.timings.features},
                  {"matching", r.timings.matching},
                  {"triangulation", r.timings.triangulation},
                  {"total", r.timings.total}};
  j["output"] =
      ok && !a.output.empty() ? nlohmann::ordered_json(a.output) : nlohmann::ordered_json(nullptr);
  j["debug"] = debug_files;
  std::cout << j.dump(2) << "\n";
  if (!ok) {
    const char* stage = c.features_left == 0 || c.features_right == 0 ? "no features"
                        : c.matches == 0                              ? "no matches"
                                                                      : "no points";
    throw NoSolution(std::string(stage) + ": features left " + std::to_string(c.features_left) +
                     ", right " + std::to_string(c.features_right) + ", matches " +
                     std::to_string(c.matches) + ", points " + std::to_string(c.points) +
                     (a.output.empty() ? "" : "; " + a.output + " not written"));
  }
  return 0;
}

CommandRegistration reg_cloud(
    "cloud",
    "Object point cloud from the scene's stereo pair (GrabCut, SIFT/ORB/AKAZE epipolar matching, "
    "triangulation) in the world frame, with the viewpoint recorded",
    [](CLI::App& app) -> RunFn {
      auto args = std::make_shared<CloudArgs>();
      app.add_option("--scene", args->scene, "Scene file with a camera block")->required();
      app.add_option("-o,--output", args->output,
                     "Cloud file: .ply, .pcd or .xyz (world frame; .ply and .pcd keep the "
                     "viewpoint)");
      app.add_flag("--no-segmentation", args->no_segmentation,
                   "Match over the whole images (no GrabCut, no ROI)");
      app.add_option("--features", args->features, "sift (default), orb or akaze");
      app.add_option("--ratio", args->ratio,
                     "Lowe's ratio test among the candidates on the epipolar line, (0, 1] (off)");
      app.add_flag(
          "--no-left-right-check", args->no_left_right_check,
          "Keep matches whose left feature is not the right one's best (the paper's rule)");
      app.add_option("--debug", args->debug,
                     "Directory for PNGs of the stages (masks, features, matches)");
      return [args] { return run_cloud(*args); };
    },
    12);

}  // namespace
}  // namespace ugrasp::cli
