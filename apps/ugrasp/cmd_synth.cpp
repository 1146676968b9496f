// `ugrasp synth`: a synthetic sparse, noisy, non-uniform cloud of a known object at a known pose
// (include/ugrasp/synth/synthetic_cloud.hpp, docs/synth.md), written as PLY/PCD/XYZ, with its
// truth record (`ugrasp.truth/1` JSON). Prints a short JSON summary on stdout.
//
// Bad input exits 2 naming the option; nothing is written unless everything succeeded (both
// files are written atomically, and the truth file is removed again if the cloud cannot be).
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "command.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/io/output_file.hpp"
#include "ugrasp/io/parse.hpp"
#include "ugrasp/io/point_cloud.hpp"
#include "ugrasp/io/shape_spec.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp::cli {
namespace {

struct SynthArgs {
  std::string shape, pose, viewpoint, points;
  std::string sigma = "0.005", depth_stretch = "1", outliers = "0", outlier_margin = "0.03";
  std::vector<std::string> bias;
  std::string seed = "1";
  bool no_occlusion = false, ascii = false, double_precision = false;
  std::string output, truth;
};

// --bias X,Y,Z[,K] (direction in the object frame, strength K, default 3) or --bias view[,K]
// (toward the viewpoint, default 2); each kind at most once.
void parse_bias(const std::vector<std::string>& values, synth::DensityBias& bias) {
  bool have_dir = false, have_view = false;
  for (const std::string& v : values) {
    const std::string what = "--bias " + v;
    if (v.rfind("view", 0) == 0) {
      if (have_view) throw InputError(what, "the view bias is given twice");
      have_view = true;
      bias.view_strength = 2.0;
      if (v.size() > 4) {
        if (v[4] != ',') throw InputError(what, "expected view or view,K");
        bias.view_strength = io::parse_number(v.substr(5), what + " (K)");
      }
      if (bias.view_strength < 0) throw InputError(what, "strength K must be >= 0");
      continue;
    }
    const std::vector<double> n = io::parse_numbers(v, -1, what);
    if (n.size() != 3 && n.size() != 4)
      throw InputError(what,
                       "expected X,Y,Z[,K] (a direction in the object frame and a "
                       "strength) or view[,K]");
    if (have_dir) throw InputError(what, "the direction bias is given twice");
    have_dir = true;
    bias.direction = Vec3(n[0], n[1], n[2]);
    if (!(bias.direction.norm() > 1e-12))
      throw InputError(what, "the direction X,Y,Z must not be zero");
    bias.direction.normalize();
    bias.direction_strength = n.size() == 4 ? n[3] : 3.0;
    if (bias.direction_strength < 0) throw InputError(what, "strength K must be >= 0");
  }
}

std::string default_truth_path(const std::string& cloud) {
  std::filesystem::path p(cloud);
  p.replace_extension(".truth.json");
  return p.string();
}

int run_synth(const SynthArgs& a) {
  // Everything is checked before anything is generated or written.
  const io::CloudFormat format = io::cloud_format_from_path(a.output);
  const Pose pose = io::parse_pose(a.pose, "--pose");
  const Vec3 viewpoint = io::parse_vec3(a.viewpoint, "--viewpoint");
  synth::SynthOptions o;
  o.points = static_cast<std::size_t>(io::parse_count(a.points, 1, 10000000, "--points"));
  o.sigma = io::parse_number(a.sigma, "--sigma");
  if (o.sigma < 0) throw InputError("--sigma", "must be >= 0 (metres)");
  o.depth_stretch = io::parse_number(a.depth_stretch, "--depth-stretch");
  if (!(o.depth_stretch > 0)) throw InputError("--depth-stretch", "must be positive");
  o.outlier_fraction = io::parse_number(a.outliers, "--outliers");
  if (!(o.outlier_fraction >= 0 && o.outlier_fraction <= 1))
    throw InputError("--outliers", "must be a fraction in [0, 1]");
  o.outlier_margin = io::parse_number(a.outlier_margin, "--outlier-margin");
  if (!(o.outlier_margin >= 0 && o.outlier_margin <= 100))
    throw InputError("--outlier-margin", "must be in [0, 100] (metres)");
  parse_bias(a.bias, o.bias);
  o.seed = io::parse_count(a.seed, 0, UINT64_MAX, "--seed");
  o.occlusion = !a.no_occlusion;
  const std::string truth_path = a.truth.empty() ? default_truth_path(a.output) : a.truth;
  if (std::filesystem::path(truth_path) == std::filesystem::path(a.output))
    throw InputError("--truth", "must differ from the cloud file");
  // Both outputs are checked before either is written (a bad --truth directory must not leave
  // a new cloud behind, nor a bad -o directory a new truth file).
  io::check_output_path(a.output);
  io::check_output_path(truth_path);
  const AnyShape shape = io::load_shape(a.shape, "--shape");

  synth::SyntheticCloud cloud = std::visit(
      [&](const auto& s) {
        try {
          return synth::make_synthetic_cloud(s, pose, viewpoint, o);
        } catch (const InputError& e) {
          throw InputError("--viewpoint/--bias", e.what());
        }
      },
      shape);

  PointCloud pc;
  pc.points = cloud.points;
  pc.viewpoint = Pose(Quat::Identity(), viewpoint);
  io::CloudWriteOptions wo;
  wo.binary = !a.ascii;
  wo.double_precision = a.double_precision;
  std::string cloud_bytes;
  try {
    cloud_bytes = io::format_point_cloud(pc, format, wo);
  } catch (const InputError& e) {  // e.g. a coordinate beyond float range: name the file
    throw InputError(a.output, std::string(e.what()) + " (--double writes doubles)");
  }
  // The truth names the cloud by file name when both sit in the same directory.
  namespace fs = std::filesystem;
  const fs::path cloud_abs = fs::absolute(a.output), truth_abs = fs::absolute(truth_path);
  const std::string cloud_ref = cloud_abs.parent_path() == truth_abs.parent_path()
                                    ? cloud_abs.filename().string()
                                    : cloud_abs.string();
  const std::string truth_text = synth::truth_to_json(cloud, a.shape, cloud_ref, describe(shape));

  std::error_code ec;
  const bool truth_existed = fs::exists(truth_path, ec);
  io::write_file_atomically(truth_path, truth_text);
  try {
    io::write_file_atomically(a.output, cloud_bytes);
  } catch (...) {
    if (!truth_existed) fs::remove(truth_path, ec);
    throw;
  }

  nlohmann::json summary;
  summary["format"] = "ugrasp.synth/1";
  summary["cloud"] = a.output;
  summary["truth"] = truth_path;
  summary["shape"] = describe(shape);
  summary["points"] = cloud.points.size();
  summary["outliers"] = cloud.outlier_indices.size();
  summary["surface_draws"] = cloud.surface_draws;
  summary["occluded"] = cloud.occluded;
  std::cout << summary.dump(2) << "\n";
  return 0;
}

CommandRegistration reg_synth(
    "synth",
    "Synthetic sparse, noisy, non-uniform cloud of a known object at a known pose, with truth",
    [](CLI::App& app) -> RunFn {
      auto args = std::make_shared<SynthArgs>();
      app.add_option("--shape", args->shape, io::kShapeSpecSyntax)->required();
      app.add_option("--pose", args->pose, "Object pose X,Y,Z,QW,QX,QY,QZ (world frame)")
          ->required();
      app.add_option("--viewpoint", args->viewpoint, "Camera position X,Y,Z (world frame)")
          ->required();
      app.add_option("--points", args->points, "Number of measurements M (>= 1)")->required();
      app.add_option("--sigma", args->sigma, "Noise standard deviation per axis, m (0.005)");
      app.add_option("--depth-stretch", args->depth_stretch,
                     "Noise std along the viewing ray = this times sigma (1)");
      app.add_option("--outliers", args->outliers, "Fraction of outliers in [0, 1] (0)");
      app.add_option("--outlier-margin", args->outlier_margin,
                     "Outlier box = object bounding box grown by this, m (0.03)");
      app.add_option("--bias", args->bias,
                     "X,Y,Z[,K]: more points where the outward normal is near X,Y,Z (object "
                     "frame), strength K (3); view[,K]: more points on surface seen face-on (2). "
                     "Density ~ exp(K n.b); may be given once of each kind")
          ->expected(1)
          ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
      app.add_option("--seed", args->seed, "Random seed (1)");
      app.add_flag("--no-occlusion", args->no_occlusion,
                   "Keep mesh points hidden behind other triangles");
      app.add_flag("--ascii", args->ascii, "Text PLY/PCD instead of binary");
      app.add_flag("--double", args->double_precision, "Coordinates as double instead of float");
      app.add_option("-o,--output", args->output, "Cloud file: .ply, .pcd or .xyz")->required();
      app.add_option("--truth", args->truth,
                     "Truth JSON (default: next to the cloud, <cloud>.truth.json)");
      return [args] { return run_synth(*args); };
    },
    20);

}  // namespace
}  // namespace ugrasp::cli
