// `ugrasp render`: a recorded stereo pair from a scene (include/ugrasp/render/scene_render.hpp,
// docs/render.md): DIR/left.png, DIR/right.png, DIR/calib.yaml and DIR/scene.yaml. Prints a JSON
// summary (ROI, baseline, object pixels, render time).
//
// Bad input exits 2 naming the file and field (a scene without truth:, object: or camera:, head
// joints of the wrong count or outside their limits, a table out of view, a bad option); nothing
// is written then.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "command.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/io/parse.hpp"
#include "ugrasp/render/scene_render.hpp"

namespace ugrasp::cli {
namespace {

struct RenderArgs {
  std::string scene, output, seed = "1", threads = "0", samples, noise;
};

int run_render(const RenderArgs& a) {
  render::RenderOptions o;
  o.seed = io::parse_count(a.seed, 0, UINT64_MAX, "--seed");
  o.threads = static_cast<unsigned>(io::parse_count(a.threads, 0, 256, "--threads"));
  if (!a.samples.empty())
    o.supersampling = static_cast<int>(io::parse_count(a.samples, 1, 8, "--supersampling"));
  if (!a.noise.empty()) {
    o.noise_sigma = io::parse_number(a.noise, "--noise");
    if (!(o.noise_sigma >= 0 && o.noise_sigma <= 50))
      throw InputError("--noise", "must be in [0, 50] grey levels");
  }
  const render::RenderFilesResult r = render::render_scene_files(a.scene, a.output, o);
  nlohmann::ordered_json j;
  j["format"] = "ugrasp.render/1";
  j["directory"] = r.directory;
  j["roi"] = r.roi;
  j["baseline"] = r.baseline;
  j["object_pixels"] = {{"left", r.object_pixels_left}, {"right", r.object_pixels_right}};
  j["seed"] = o.seed;
  j["render_seconds"] = r.render_seconds;
  std::cout << j.dump(2) << "\n";
  return 0;
}

CommandRegistration reg_render(
    "render",
    "Render a scene's stereo pair (ray casting through the robot's eye cameras): writes "
    "left.png, right.png, calib.yaml and scene.yaml into a directory",
    [](CLI::App& app) -> RunFn {
      auto args = std::make_shared<RenderArgs>();
      app.add_option("--scene", args->scene,
                     "Scene file with truth:, object: and camera: {head_joints | left_pose}")
          ->required();
      app.add_option("-o,--output", args->output, "Output directory (created if missing)")
          ->required();
      app.add_option("--seed", args->seed, "Seed of the sensor noise (default 1)");
      app.add_option("--threads", args->threads, "Threads, 0 = all cores (default 0)");
      app.add_option("--supersampling", args->samples,
                     "Rays per pixel along each axis, 1-8 (default 2: 4 rays)");
      app.add_option("--noise", args->noise, "Sensor noise sigma, grey levels of 255 (default 2)");
      return [args] { return run_render(*args); };
    },
    11);

}  // namespace
}  // namespace ugrasp::cli
