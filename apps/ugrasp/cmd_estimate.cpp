// `ugrasp estimate`: the pose distribution of an object of known shape from a sparse cloud
// (paper §3; include/ugrasp/estimate/estimate.hpp, docs/estimate.md).
//
//   ugrasp estimate --shape SPEC --cloud FILE --viewpoint X,Y,Z [--sigma S] [--iterations N]
//                   [--per-neighborhood M] [--keep-fraction F] [--outlier-model trimmed|mixture]
//                   [--outlier-fraction W] [--outlier-radius R] [--max-particles P]
//                   [--max-final-particles P] [--hold-zoom-ess F] [--min-ess E]
//                   [--max-points P] [--scene scene.yaml] [--time-limit S] [--seed K]
//                   [--threads T] [-o particles.json] [--ply FILE]
//
// Writes particles.json (ugrasp.particles/1) to -o FILE or stdout, and with --ply the particles
// as small coordinate frames coloured by weight. A progress bar goes to stderr when stderr is a
// terminal. Everything is checked before the estimate runs; bad input exits 2 naming the option
// or the file and field, and no output file is written. With --scene the scene file's table and
// obstacles are a prior (include/ugrasp/estimate/cloud_prior.hpp). When the best particle does
// not fit the noise model or the object (goodness_of_fit.hpp), a warning goes to stderr and
// the file says so (`fit`, never ready_to_grasp); the exit code stays 0. With --time-limit the
// series stops after the iteration that spends it: the files hold that iteration's weighted set,
// particles.json says "time_limit_reached": true, and the exit code is 3 (docs/cli.md).
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "command.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/estimate/particles_file.hpp"
#include "ugrasp/io/output_file.hpp"
#include "ugrasp/io/parse.hpp"
#include "ugrasp/io/point_cloud.hpp"
#include "ugrasp/io/scene_file.hpp"
#include "ugrasp/io/shape_spec.hpp"

namespace ugrasp::cli {
namespace {

struct EstimateArgs {
  std::string shape, cloud, viewpoint;
  std::string sigma = "0.005", iterations = "35", per_neighborhood = "15", keep_fraction = "0.8";
  std::string seed = "1", threads = "0", max_particles, max_final_particles, ray_stretch = "1";
  std::string output, ply, hold_zoom, min_ess, max_points, scene, time_limit;
  std::string outlier_model = "trimmed", outlier_fraction, outlier_radius;
  bool no_fold = false;
};

// A one-line bar on stderr, only when stderr is a terminal (docs/design.md "Command line").
class ProgressBar {
 public:
  ProgressBar() : enabled_(isatty(fileno(stderr)) == 1) {}
  void update(int done, int total) {
    if (!enabled_ || total <= 0) return;
    const int width = 30, filled = width * done / total;
    std::fprintf(stderr, "\rugrasp estimate [%.*s%*s] %d/%d", filled,
                 "##############################", width - filled, "", done, total);
    if (done >= total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  bool enabled_;
};

// A cloud far larger than the object is most often in the wrong unit (millimetres) or holds the
// whole scene: warn before the estimate, without refusing (the fit test after it decides).
void warn_on_implausible_extent(const std::vector<Vec3>& points, const AnyShape& shape,
                                const std::string& cloud_name) {
  constexpr double kMaxDiameters = 10.0;
  Vec3 lo = points.front(), hi = points.front();
  for (const Vec3& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = (hi - lo).norm();  // the diagonal of the cloud's bounding box
  const double diameter =
      2.0 * std::visit([](const auto& s) { return double(s.bounding_radius()); }, shape);
  if (extent > kMaxDiameters * diameter)
    std::fprintf(stderr,
                 "ugrasp estimate: warning: the cloud's extent in %s (%.4g m) is more than %g "
                 "times the object's bounding diameter (%.4g m): is it in millimetres, or does "
                 "it hold more than the object?\n",
                 cloud_name.c_str(), extent, kMaxDiameters, diameter);
}

// Memory grows with the cloud as read (the file's bytes and 24 bytes per point; docs/hardening.md
// "Huge inputs"); the likelihood only ever holds --max-points of them. Above this many points
// say so, and thin before the estimate's own copies (run_estimate).
constexpr std::size_t kHugeCloudPoints = 1000000;

void warn_on_huge_cloud(std::size_t points, std::size_t max_points, const std::string& name) {
  if (points <= kHugeCloudPoints) return;
  if (max_points != 0)
    std::fprintf(stderr,
                 "ugrasp estimate: warning: %s holds %zu points; the estimate uses a random %zu "
                 "of them (--max-points): thin the cloud before (e.g. a voxel grid) to save "
                 "memory and reading time\n",
                 name.c_str(), points, max_points);
  else
    std::fprintf(stderr,
                 "ugrasp estimate: warning: %s holds %zu points and --max-points 0 uses every "
                 "one: each of the estimate's potential evaluations visits them all\n",
                 name.c_str(), points);
}

// Every potential evaluation asks the mesh for each kept point's closest surface point, and on
// finer meshes each query visits more leaves: measured on one 20-point cloud of a 6 cm blob,
// 2.4 / 8.3 / 37 s of CPU at 10^4 / 10^5 / 10^6 triangles (docs/hardening.md "Huge inputs").
constexpr std::size_t kHugeMeshTriangles = 100000;

void warn_on_huge_mesh(const AnyShape& shape, const std::string& spec) {
  const auto* mesh = std::get_if<TriangleMesh>(&shape);
  if (!mesh || mesh->triangles().size() <= kHugeMeshTriangles) return;
  std::fprintf(stderr,
               "ugrasp estimate: warning: %s has %zu triangles; the estimate's time grows with "
               "them (about a minute of CPU at 10^6, seconds at 10^4): consider a simplified "
               "mesh, or --time-limit\n",
               spec.c_str(), mesh->triangles().size());
}

constexpr double kMaxTimeLimit = 86400.0;  // s: a day; longer is a typo, not a budget

int run_estimate(const EstimateArgs& a) {
  const double t_start = estimate::monotonic_seconds();
  // 1. Options, before any file is read.
  estimate::EstimateOptions opt;
  opt.likelihood.noise.sigma = io::parse_number(a.sigma, "--sigma");
  if (!(opt.likelihood.noise.sigma > 0.0))
    throw InputError("--sigma", "must be a positive number of metres (got " + a.sigma + ")");
  opt.likelihood.noise.ray_stretch = io::parse_number(a.ray_stretch, "--ray-stretch");
  if (!(opt.likelihood.noise.ray_stretch >= 1.0))
    throw InputError("--ray-stretch", "must be >= 1 (got " + a.ray_stretch + ")");
  opt.likelihood.keep_fraction = io::parse_number(a.keep_fraction, "--keep-fraction");
  if (!(opt.likelihood.keep_fraction > 0.0 && opt.likelihood.keep_fraction <= 1.0))
    throw InputError("--keep-fraction", "must be in (0, 1] (got " + a.keep_fraction + ")");
  if (a.outlier_model == "mixture")
    opt.likelihood.outlier_model = estimate::OutlierModel::kMixture;
  else if (a.outlier_model != "trimmed")
    throw InputError("--outlier-model",
                     "must be trimmed or mixture (got \"" + a.outlier_model + "\")");
  if (!a.outlier_fraction.empty()) {
    opt.likelihood.outlier_fraction = io::parse_number(a.outlier_fraction, "--outlier-fraction");
    if (!(opt.likelihood.outlier_fraction > 0.0 && opt.likelihood.outlier_fraction < 1.0))
      throw InputError("--outlier-fraction", "must be in (0, 1) (got " + a.outlier_fraction + ")");
  }
  if (!a.outlier_radius.empty()) {
    opt.likelihood.outlier_radius = io::parse_number(a.outlier_radius, "--outlier-radius");
    if (!(opt.likelihood.outlier_radius > 0.0 && opt.likelihood.outlier_radius <= 100.0))
      throw InputError("--outlier-radius",
                       "must be in (0, 100] metres (got " + a.outlier_radius + ")");
  }
  opt.series.iterations = static_cast<int>(io::parse_count(a.iterations, 1, 1000, "--iterations"));
  opt.series.per_neighborhood =
      static_cast<int>(io::parse_count(a.per_neighborhood, 1, 10000, "--per-neighborhood"));
  opt.series.seed = io::parse_count(a.seed, 0, UINT64_MAX, "--seed");
  opt.series.threads = static_cast<unsigned>(io::parse_count(a.threads, 0, 1024, "--threads"));
  if (!a.max_particles.empty())
    opt.series.max_particles = io::parse_count(a.max_particles, 1, 100000000, "--max-particles");
  if (!a.max_final_particles.empty())
    opt.series.max_final_particles =
        io::parse_count(a.max_final_particles, 1, 100000000, "--max-final-particles");
  if (!a.hold_zoom.empty()) {
    opt.series.hold_zoom_ess_fraction = io::parse_number(a.hold_zoom, "--hold-zoom-ess");
    if (!(opt.series.hold_zoom_ess_fraction >= 0.0 && opt.series.hold_zoom_ess_fraction <= 1.0))
      throw InputError("--hold-zoom-ess", "must be in [0, 1] (got " + a.hold_zoom + ")");
  }
  if (!a.min_ess.empty()) {
    opt.series.min_effective_particles = io::parse_number(a.min_ess, "--min-ess");
    if (!(opt.series.min_effective_particles >= 0.0) ||
        !std::isfinite(opt.series.min_effective_particles))
      throw InputError("--min-ess", "must be a number >= 0 (got " + a.min_ess + ")");
  }
  if (!a.max_points.empty()) {
    opt.thinning.max_points = io::parse_count(a.max_points, 0, 100000000, "--max-points");
    if (opt.thinning.max_points != 0 && opt.thinning.max_points < estimate::kMinimumPoints)
      throw InputError("--max-points",
                       "must be 0 (never thin) or at least 3 (got " + a.max_points + ")");
  }
  if (!a.time_limit.empty()) {
    opt.series.time_limit = io::parse_number(a.time_limit, "--time-limit");
    if (!(opt.series.time_limit > 0.0 && opt.series.time_limit <= kMaxTimeLimit))
      throw InputError("--time-limit", "must be a positive number of seconds, at most 86400 (got " +
                                           a.time_limit + ")");
  }
  opt.series.fold_continuous_symmetry = !a.no_fold;
  if (!a.output.empty() && a.output == a.ply)
    throw InputError("--ply", "must differ from the -o file");
  // Both outputs are checked before the estimate: a bad -o must not leave the --ply file behind.
  io::check_output_path(a.output.empty() || a.output == "-" ? "" : a.output);
  if (!a.ply.empty()) io::check_output_path(a.ply);

  // 2. Inputs.
  if (!a.scene.empty()) {
    const io::Scene scene = io::load_scene_file(a.scene);
    opt.scene.boxes.push_back({scene.table.name, scene.table.pose, scene.table.size});
    for (const io::SceneBox& b : scene.obstacles)
      opt.scene.boxes.push_back({b.name, b.pose, b.size});
  }
  const AnyShape shape = io::load_shape(a.shape, "--shape");
  warn_on_huge_mesh(shape, a.shape);
  PointCloud cloud = io::read_point_cloud(a.cloud);
  if (cloud.skipped_nan_points > 0)
    std::fprintf(stderr,
                 "ugrasp estimate: warning: %s: skipped %zu of %zu points with x, y and z all "
                 "NaN (no depth in an organised cloud)\n",
                 a.cloud.c_str(), cloud.skipped_nan_points,
                 cloud.skipped_nan_points + cloud.points.size());
  warn_on_huge_cloud(cloud.points.size(), opt.thinning.max_points, a.cloud);
  Vec3 viewpoint;
  std::string viewpoint_source = "--viewpoint";
  if (!a.viewpoint.empty()) {
    viewpoint = io::parse_vec3(a.viewpoint, "--viewpoint");
  } else if (cloud.viewpoint) {
    viewpoint = cloud.viewpoint->translation;
    viewpoint_source = "cloud file";
  } else {
    throw InputError("--viewpoint", "missing: give the camera position X,Y,Z (the cloud file " +
                                        a.cloud + " records no viewpoint)");
  }
  estimate::validate_estimate_input(cloud.points, viewpoint, opt, a.cloud);
  warn_on_implausible_extent(cloud.points, shape, a.cloud);
  // A huge cloud is thinned here, before the estimate copies it (twice): the same subset, as
  // this is the thinning the estimate applies, and a thinned cloud passes through it unchanged.
  // With a scene the points on its boxes go first, so the estimate thins.
  const std::size_t read_points = cloud.points.size();
  const bool thinned_here =
      opt.scene.boxes.empty() && read_points > kHugeCloudPoints && opt.thinning.max_points != 0;
  if (thinned_here)
    cloud.points = estimate::thin_cloud(cloud.points, opt.thinning.max_points).points;

  // 3. Estimate.
  ProgressBar bar;
  estimate::PoseEstimate est = std::visit(
      [&](const auto& s) {
        return estimate::estimate_pose(s, cloud.points, viewpoint, opt,
                                       [&bar](int done, int total) { bar.update(done, total); });
      },
      shape);
  if (thinned_here) {
    est.input_points = read_points;
    est.thinned = true;
  }

  // 4. Outputs: everything is formatted before anything is written.
  estimate::ParticlesFileContext ctx;
  ctx.shape = a.shape;
  ctx.shape_description = describe(shape);
  ctx.cloud = a.cloud;
  ctx.viewpoint = viewpoint;
  ctx.viewpoint_source = viewpoint_source;
  ctx.options = opt;
  std::string ply_bytes;
  if (!a.ply.empty()) {
    estimate::FramesPlyOptions po;
    po.axis_length =
        0.5 * std::visit([](const auto& s) { return double(s.bounding_radius()); }, shape);
    ply_bytes = estimate::particle_frames_ply(est.series.particles, po);
  }
  ctx.total_seconds = estimate::monotonic_seconds() - t_start;
  const std::string json_text = estimate::particles_json(est, ctx);
  if (!a.ply.empty()) io::write_file_atomically(a.ply, ply_bytes);
  io::write_output(a.output, json_text);
  if (!est.fit.consistent)
    std::fprintf(stderr,
                 "ugrasp estimate: warning: the cloud does not fit the model (%s); the "
                 "estimate is not ready to grasp\n",
                 est.fit.reason.c_str());
  if (est.series.time_limit_reached)  // exit 3, the files written
    throw NoSolution("the time limit (" + a.time_limit + " s) bound after iteration " +
                     std::to_string(est.series.trace.size()) + " of " +
                     std::to_string(opt.series.iterations) +
                     ": the output holds that iteration's particles (time_limit_reached)");
  return 0;
}

CommandRegistration reg_estimate(
    "estimate",
    "Pose distribution of a known object from a sparse cloud (Scaling Series particle filter)",
    [](CLI::App& app) -> RunFn {
      auto args = std::make_shared<EstimateArgs>();
      app.add_option("--shape", args->shape, io::kShapeSpecSyntax)->required();
      app.add_option("--cloud", args->cloud, "Point cloud (.ply, .pcd, .xyz), metres, world frame")
          ->required();
      app.add_option("--viewpoint", args->viewpoint,
                     "Camera position X,Y,Z, world frame (default: the one the cloud file "
                     "records, if any)");
      app.add_option("--sigma", args->sigma, "Sensor noise std per axis, m (0.005)");
      app.add_option("--ray-stretch", args->ray_stretch,
                     "Noise std along each viewing ray = this times sigma (1)");
      app.add_option("--iterations", args->iterations, "Scaling Series iterations N (35)");
      app.add_option("--per-neighborhood", args->per_neighborhood,
                     "Particles per delta-neighbourhood M (15)");
      app.add_option("--keep-fraction", args->keep_fraction,
                     "Fraction of best-explained points that count, (0, 1] (0.8)");
      app.add_option("--outlier-model", args->outlier_model,
                     "trimmed (the paper's: only --keep-fraction of the points count) or "
                     "mixture (every point, Gaussian-uniform mixture) (trimmed)");
      app.add_option("--outlier-fraction", args->outlier_fraction,
                     "mixture: prior outlier fraction w, (0, 1) (0.5)");
      app.add_option("--outlier-radius", args->outlier_radius,
                     "mixture: outliers uniform in a ball of this radius, m (0.05)");
      app.add_option("--max-particles", args->max_particles,
                     "Cap on the particles of one iteration (3000)");
      app.add_option("--max-final-particles", args->max_final_particles,
                     "Cap on the returned particle set (20000)");
      app.add_option("--hold-zoom-ess", args->hold_zoom,
                     "Hold the zoom after a capped iteration whose ESS is at least this "
                     "fraction of its particles, [0, 1]; 1 = the paper's schedule (1)");
      app.add_option("--min-ess", args->min_ess,
                     "Adaptive tempering: keep at least this effective sample size (or half "
                     "the particles) per iteration; 0 = the paper's schedule (60)");
      app.add_option("--max-points", args->max_points,
                     "Thin denser clouds to this many points (random subset); 0 = never (400)");
      app.add_option("--scene", args->scene,
                     "Scene file (ugrasp.scene/1): its table and obstacles are a prior");
      app.add_option("--time-limit", args->time_limit,
                     "Stop the series after the iteration that spends this many seconds and "
                     "write its particles, exit 3 (none)");
      app.add_flag("--no-fold", args->no_fold,
                   "Sample rotations about a continuous symmetry axis too (slower)");
      app.add_option("--seed", args->seed, "Random seed (1)");
      app.add_option("--threads", args->threads, "Worker threads, 0 = all cores (0)");
      app.add_option("-o,--output", args->output, "particles.json (default: stdout)");
      app.add_option("--ply", args->ply, "Particles as coordinate frames (PLY mesh)");
      return [args] { return run_estimate(*args); };
    },
    30);

}  // namespace
}  // namespace ugrasp::cli
