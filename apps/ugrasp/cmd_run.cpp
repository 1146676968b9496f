// `ugrasp run`: every stage over one scene -- stereo pair -> cloud -> pose distribution -> grasps
// -> reach -- with a summary and pictures (docs/run.md).
//
//   ugrasp run SCENE.yaml [-o OUTDIR] [--config run.yaml] [--cloud FILE] [--seed K] [--threads T]
//              [--no-pictures]
//
// The stages are the sub-commands themselves (`cloud`, `estimate`, `grasp`, `plan`), called in
// this process with the arguments a user would type, so OUTDIR holds exactly the files the
// commands write one by one. Everything goes to a temporary directory beside OUTDIR first: bad
// input (exit 2) leaves nothing behind; a stage that finds no solution (exit 3) stops the chain,
// and the files made so far are kept with summary.json saying where it stopped.
#include <yaml-cpp/yaml.h>

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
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
#include "ugrasp/report/run_pictures.hpp"
#include "ugrasp/robot/model.hpp"
#include "ugrasp/version.hpp"
#include "ugrasp/vision/calibration.hpp"
#include "ugrasp/vision/stereo_cloud.hpp"

namespace ugrasp::cli {
namespace {

namespace fs = std::filesystem;
using ordered_json = nlohmann::ordered_json;

struct RunArgs {
  std::string scene, output = "ugrasp-run", config, cloud, seed, threads;
  bool no_pictures = false;
};

// The stages in order, and the options `run` sets itself (a config may not override them).
struct StageSpec {
  const char* name;
  std::vector<std::string> reserved;
};
const std::vector<StageSpec>& stage_specs() {
  static const std::vector<StageSpec> specs = {
      {"cloud", {"scene", "output", "debug"}},
      {"estimate", {"shape", "cloud", "output", "ply", "scene", "seed", "threads"}},
      {"grasp", {"shape", "particles", "scene", "output", "seed", "threads"}},
      {"plan", {"scene", "particles", "grasps", "output", "seed", "threads"}},
  };
  return specs;
}

std::string secs(double s) {
  std::ostringstream o;
  o.precision(3);
  o << s;
  return o.str();
}

const CommandInfo* find_command(const std::string& name) {
  for (const auto& c : command_registry())
    if (c.name == name) return &c;
  return nullptr;
}

// Extra arguments per stage from a config file:
//   format: ugrasp.run_config/1     # optional
//   estimate: {sigma: 0.004, iterations: 30}
//   grasp: {mode: robust, representatives: 100}
//   plan: {planner: bitrrt, time-limit: 2}
//   cloud: {features: orb, no-segmentation: true}
// A key is a long option of that stage's command (`ugrasp <stage> --help`); true adds a flag,
// false leaves it out, a list gives several values. Unknown stages and options are errors.
std::map<std::string, std::vector<std::string>> read_config(const std::string& path) {
  std::map<std::string, std::vector<std::string>> extra;
  if (path.empty()) return extra;
  YAML::Node root;
  try {
    root = YAML::Load(io::read_text_file(path));
  } catch (const YAML::Exception& e) {
    throw InputError(path, "line " + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(path, "expected a mapping of stage: {option: value}");
  for (const auto& kv : root) {
    const int line = kv.first.Mark().line + 1;
    const std::string at = path + ": line " + std::to_string(line);
    if (!kv.first.IsScalar()) throw InputError(at, "a key must be a stage name, not a list or map");
    const std::string stage = kv.first.as<std::string>();
    if (stage == "format") {
      if (kv.second.as<std::string>("") != "ugrasp.run_config/1")
        throw InputError(at, "format: expected ugrasp.run_config/1");
      continue;
    }
    const auto spec = std::find_if(stage_specs().begin(), stage_specs().end(),
                                   [&](const StageSpec& s) { return stage == s.name; });
    if (spec == stage_specs().end())
      throw InputError(
          at, "unknown key '" + stage + "' (allowed: format, cloud, estimate, grasp, plan)");
    if (!kv.second.IsMap()) throw InputError(at, stage + ": expected {option: value, ...}");
    const CommandInfo* cmd = find_command(stage);
    if (!cmd) throw InputError(at, stage + ": this build has no '" + stage + "' command");
    CLI::App probe{stage};
    cmd->setup(probe);
    auto& args = extra[stage];
    for (const auto& opt : kv.second) {
      if (!opt.first.IsScalar())
        throw InputError(path + ": line " + std::to_string(opt.first.Mark().line + 1),
                         stage + ": an option name must be a word, not a list or map");
      const std::string key = opt.first.as<std::string>();
      const std::string where =
          path + ": line " + std::to_string(opt.first.Mark().line + 1) + ": " + stage + "." + key;
      if (std::find(spec->reserved.begin(), spec->reserved.end(), key) != spec->reserved.end())
        throw InputError(where, "set by ugrasp run itself, not by the config");
      const CLI::Option* o = probe.get_option_no_throw("--" + key);
      if (!o || key.empty() || key == "help") {
        std::string allowed;
        for (const CLI::Option* x : probe.get_options()) {
          const std::string n = x->get_name(false, true);
          if (n.rfind("--", 0) != 0 || n == "--help") continue;
          if (std::find(spec->reserved.begin(), spec->reserved.end(), n.substr(2)) !=
              spec->reserved.end())
            continue;
          allowed += (allowed.empty() ? "" : ", ") + n.substr(2);
        }
        throw InputError(where, "unknown option (allowed: " + allowed + ")");
      }
      const YAML::Node& v = opt.second;
      if (v.IsScalar() && o->get_expected_max() == 0) {  // a flag
        bool on = false;
        if (!YAML::convert<bool>::decode(v, on))
          throw InputError(where, "a flag: expected true or false");
        if (on) args.push_back("--" + key);
      } else if (v.IsScalar()) {
        args.push_back("--" + key);
        args.push_back(v.Scalar());
      } else if (v.IsSequence() && v.size() > 0) {
        args.push_back("--" + key);
        for (const auto& x : v) {
          if (!x.IsScalar()) throw InputError(where, "expected a list of plain values");
          args.push_back(x.Scalar());
        }
      } else {
        throw InputError(where, "expected a value, true/false or a list of values");
      }
    }
  }
  return extra;
}

struct StageRun {
  std::string name;
  std::vector<std::string> args;
  int exit_code = 0;
  double seconds = 0;
  std::string message;      // the NoSolution reason when exit_code == 3
  std::string stdout_text;  // what the command printed (e.g. `cloud`'s counts)
};

// Runs sub-command `name` with `args` as if typed after `ugrasp name`. InputError propagates
// (the run's bad input); NoSolution becomes exit code 3 with its message.
StageRun run_stage(const std::string& name, std::vector<std::string> args) {
  const CommandInfo* cmd = find_command(name);
  if (!cmd) throw InputError("ugrasp run", "this build has no '" + name + "' command");
  StageRun r;
  r.name = name;
  r.args = args;
  CLI::App app{name};
  const RunFn fn = cmd->setup(app);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them reversed
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw InputError("ugrasp " + name, std::string("arguments: ") + e.what());
  }
  std::cerr << "ugrasp run: " << name << "\n";
  const auto t0 = std::chrono::steady_clock::now();
  // The stage's stdout (results the command prints rather than writes) is kept for the summary.
  std::ostringstream captured;
  std::streambuf* const saved = std::cout.rdbuf(captured.rdbuf());
  try {
    r.exit_code = fn();
  } catch (const NoSolution& e) {
    r.exit_code = 3;
    r.message = e.what();
  } catch (...) {
    std::cout.rdbuf(saved);
    throw;
  }
  std::cout.rdbuf(saved);
  r.stdout_text = captured.str();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

ordered_json read_json_file(const std::string& path) {
  return ordered_json::parse(io::read_text_file(path));
}

// What a person reads first: per stage time and outcome, the counts, the chosen grasp.
ordered_json summary_json(const RunArgs& a, const io::Scene& scene,
                          const std::vector<StageRun>& stages, const fs::path& dir,
                          double total_seconds, const std::vector<std::string>& pictures) {
  ordered_json j;
  j["format"] = "ugrasp.run/1";
  j["version"] = kVersion;
  j["scene"] = scene.path;
  j["object"] = scene.object;
  if (!a.config.empty()) j["config"] = a.config;
  ordered_json st = ordered_json::array();
  for (const auto& s : stages) {
    ordered_json e{
        {"stage", s.name}, {"seconds", s.seconds}, {"exit_code", s.exit_code}, {"args", s.args}};
    if (!s.message.empty()) e["no_solution"] = s.message;
    st.push_back(e);
  }
  j["stages"] = st;
  j["total_seconds"] = total_seconds;
  const bool complete =
      !stages.empty() && stages.back().name == "plan" && stages.back().exit_code == 0;
  j["complete"] = complete;
  if (!stages.empty() && stages.back().exit_code != 0) j["stopped_at"] = stages.back().name;

  // Counts from the stage files (the commands wrote them; their formats are ugrasp's own).
  if (fs::exists(dir / "cloud.json")) j["cloud"] = read_json_file((dir / "cloud.json").string());
  if (fs::exists(dir / "particles.json")) {
    const ordered_json p = read_json_file((dir / "particles.json").string());
    ordered_json e;
    for (const char* k : {"ready_to_grasp", "readiness", "spread", "best", "timing"})
      if (p.contains(k)) e[k] = p[k];
    if (p.contains("particles")) e["particles"] = p["particles"].size();
    if (p.contains("clusters")) e["clusters"] = p["clusters"].size();
    j["estimate"] = e;
  }
  bool ready = true;
  if (j.contains("estimate") && j["estimate"].contains("ready_to_grasp"))
    ready = j["estimate"]["ready_to_grasp"].get<bool>();
  if (fs::exists(dir / "grasps.json")) {
    const ordered_json g = read_json_file((dir / "grasps.json").string());
    ordered_json e;
    if (g.contains("counts")) e["counts"] = g["counts"];
    if (g.contains("mode")) e["mode"] = g["mode"];
    if (g.contains("grasps") && !g["grasps"].empty()) {
      const auto& best = g["grasps"][0];
      e["best"] = {{"index", 0},
                   {"score", best.value("score", 0.0)},
                   {"hand_pose", best["hand_pose"]},
                   {"approach", best["approach"]}};
    }
    j["grasp"] = e;
  }
  if (fs::exists(dir / "path.json")) {
    const ordered_json p = read_json_file((dir / "path.json").string());
    ordered_json e;
    for (const char* k : {"grasp_index", "grasps_tried", "planner", "planning_time",
                          "mechanical_work", "length", "min_clearance"})
      if (p.contains(k)) e[k] = p[k];
    if (p.contains("waypoints")) e["waypoints"] = p["waypoints"].size();
    j["plan"] = e;
  }
  // §3.3: a grasp chosen on an estimate that is not ready is still reported, flagged.
  j["ready_to_grasp"] = ready;
  if (!ready)
    j["warning"] =
        "the pose estimate is not ready to grasp (paper §3.3): the grasp is the best for what "
        "is known, but a new view should be taken before executing it";
  j["pictures"] = pictures;
  return j;
}

// The pictures of what the stages wrote in `dir` (report/run_pictures.hpp).
std::vector<std::string> draw_pictures(const io::Scene& scene, const fs::path& dir,
                                       const std::string& cloud) {
  if (!fs::exists(dir / "particles.json")) return {};
  const robot::RobotModel model = robot::load_robot_model(scene.robot);
  const vision::StereoCalibration calib =
      vision::read_stereo_calibration(scene.camera->calibration);
  report::RunPictureInput in;
  in.left_image = scene.camera->left_image;
  in.camera.intrinsics = calib.M1;
  in.camera.distortion.assign(calib.D1.data(), calib.D1.data() + calib.D1.size());
  in.camera.camera_in_world = vision::left_camera_pose(scene, model);
  const AnyShape shape = io::load_shape(scene.object, scene.path + ": object");
  in.object = &shape;
  in.particles = estimate::read_particles_file((dir / "particles.json").string()).particles;
  in.cloud = io::read_point_cloud(cloud).points;
  in.hand = model.find_hand(scene.arm + "_hand");
  if (fs::exists(dir / "grasps.json")) {
    const ordered_json g = read_json_file((dir / "grasps.json").string());
    for (const auto& x : g["grasps"]) {
      const auto& p = x["hand_pose"]["position"];
      const auto& q = x["hand_pose"]["orientation"];
      const auto& ap = x["approach"];
      report::PictureGrasp pg;
      pg.palm =
          Pose(Quat(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(), q[3].get<double>())
                   .normalized(),
               Vec3(p[0].get<double>(), p[1].get<double>(), p[2].get<double>()));
      pg.approach = Vec3(ap[0].get<double>(), ap[1].get<double>(), ap[2].get<double>());
      pg.score = x.value("score", 0.0);
      in.grasps.push_back(pg);
    }
  }
  return report::draw_run_pictures(in, dir.string());
}

// Moves the finished files from the temporary directory into `out` (created if needed).
void publish(const fs::path& tmp, const fs::path& out) {
  std::error_code ec;
  if (!fs::exists(out)) {
    fs::rename(tmp, out, ec);
    if (!ec) return;
    fs::create_directories(out);
  }
  for (const auto& e : fs::directory_iterator(tmp)) {
    const fs::path target = out / e.path().filename();
    fs::remove_all(target);
    fs::rename(e.path(), target);
  }
  fs::remove_all(tmp);
}

// Makes `path` absolute (the stages run with the staging directory as working directory).
std::string absolute(const std::string& path) {
  return path.empty() ? path : fs::absolute(path).lexically_normal().string();
}

// The working directory for a scope, restored on the way out (also on exceptions).
struct WorkingDirectory {
  fs::path saved = fs::current_path();
  explicit WorkingDirectory(const fs::path& dir) { fs::current_path(dir); }
  ~WorkingDirectory() {
    std::error_code ec;
    fs::current_path(saved, ec);
  }
  WorkingDirectory(const WorkingDirectory&) = delete;
  WorkingDirectory& operator=(const WorkingDirectory&) = delete;
};

int run_all(RunArgs a) {
  const auto t0 = std::chrono::steady_clock::now();
  // Everything the user named is checked before anything is written.
  a.scene = absolute(a.scene);
  a.cloud = absolute(a.cloud);
  const io::Scene scene = io::load_scene_file(a.scene);
  if (scene.object.empty())
    throw InputError(a.scene, "object: missing (ugrasp run needs the object's model)");
  if (a.cloud.empty() && !scene.camera)
    throw InputError(a.scene,
                     "camera: missing (no stereo pair to make a cloud from; give --cloud FILE)");
  if (!a.cloud.empty() && !fs::is_regular_file(a.cloud))
    throw InputError(a.cloud, "--cloud: cannot read: missing");
  // Read once here so that a malformed cloud is named as the user gave it, not as the staged
  // copy (cloud.ply) that the estimate stage reads.
  if (!a.cloud.empty()) io::read_point_cloud(a.cloud);
  if (!a.seed.empty()) io::parse_count(a.seed, 0, UINT32_MAX, "--seed");
  if (!a.threads.empty()) io::parse_count(a.threads, 0, 1024, "--threads");
  auto extra = read_config(a.config);

  const fs::path out = fs::absolute(a.output).lexically_normal();
  if (fs::exists(out) && !fs::is_directory(out))
    throw InputError(a.output, "-o: exists and is not a directory");
  const fs::path parent = out.parent_path();
  if (!fs::is_directory(parent))
    throw InputError(a.output, "-o: the parent directory does not exist");

  // The stages write into a staging directory beside OUTDIR, under the names they will have
  // there, so every file's echo of its inputs ("cloud": "cloud.ply") stays true once published.
  const fs::path tmp =
      parent / ("." + out.filename().string() + ".tmp." + std::to_string(long(getpid())));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const auto common = [&](std::vector<std::string> v) {
    if (!a.seed.empty()) v.insert(v.end(), {"--seed", a.seed});
    if (!a.threads.empty()) v.insert(v.end(), {"--threads", a.threads});
    return v;
  };
  const auto with_extra = [&](const char* stage, std::vector<std::string> v) {
    const auto& e = extra[stage];
    v.insert(v.end(), e.begin(), e.end());
    return v;
  };

  std::vector<StageRun> stages;
  std::vector<std::string> pictures;
  ordered_json summary;
  std::string cloud = "cloud.ply";
  try {
    const WorkingDirectory in_staging(tmp);
    if (a.cloud.empty()) {
      fs::create_directories("debug");
      stages.push_back(run_stage(
          "cloud", with_extra("cloud", {"--scene", a.scene, "-o", cloud, "--debug", "debug"})));
      if (!stages.back().stdout_text.empty())
        io::write_file_atomically("cloud.json", stages.back().stdout_text);
      // A pair that yields fewer points than the estimate needs is a scene without a solution
      // (exit 3, like a pair without features), not bad input: the pair itself was fine.
      StageRun& c = stages.back();
      if (c.exit_code == 0) {
        const auto points =
            ordered_json::parse(c.stdout_text)["counts"]["points"].get<std::size_t>();
        if (points < estimate::kMinimumPoints) {
          c.exit_code = 3;
          c.message = "too few points: " + std::to_string(points) +
                      ", the pose estimate needs at least " +
                      std::to_string(estimate::kMinimumPoints);
        }
      }
    } else {
      cloud = "cloud" + fs::path(a.cloud).extension().string();
      fs::copy_file(a.cloud, cloud);
    }
    if (stages.empty() || stages.back().exit_code == 0)
      stages.push_back(
          run_stage("estimate",
                    with_extra("estimate", common({"--shape", scene.object, "--cloud", cloud, "-o",
                                                   "particles.json", "--ply", "particles.ply"}))));
    if (stages.back().exit_code == 0)
      stages.push_back(run_stage(
          "grasp",
          with_extra("grasp", common({"--shape", scene.object, "--particles", "particles.json",
                                      "--scene", a.scene, "-o", "grasps.json"}))));
    if (stages.back().exit_code == 0)
      stages.push_back(run_stage(
          "plan", with_extra("plan", common({"--scene", a.scene, "--particles", "particles.json",
                                             "--grasps", "grasps.json", "-o", "path.json"}))));
    if (!a.no_pictures && scene.camera) pictures = draw_pictures(scene, ".", cloud);
    const double total =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    summary = summary_json(a, scene, stages, ".", total, pictures);
    io::write_file_atomically("summary.json", summary.dump(1) + "\n");
  } catch (const InputError& e) {
    fs::remove_all(tmp);
    // A stage's option that the config set is named with the config file.
    const std::string msg = e.what();
    for (const auto& [stage, args] : extra)
      for (const std::string& arg : args)
        if (arg.rfind("--", 0) == 0 && msg.rfind(arg + ": ", 0) == 0)
          throw InputError(a.config, stage + ": " + msg);
    throw;
  } catch (...) {
    fs::remove_all(tmp);
    throw;
  }
  publish(tmp, out);

  std::cerr << "ugrasp run: " << (summary["complete"].get<bool>() ? "done" : "stopped") << " in "
            << secs(summary["total_seconds"].get<double>()) << " s; results in " << out.string()
            << "\n";
  for (const auto& s : stages)
    std::cerr << "  " << s.name << ": " << secs(s.seconds) << " s"
              << (s.exit_code ? " (no solution: " + s.message + ")" : "") << "\n";
  if (!summary["ready_to_grasp"].get<bool>())
    std::cerr << "ugrasp run: warning: " << summary["warning"].get<std::string>() << "\n";
  return stages.back().exit_code;
}

CommandRegistration reg_run(
    "run", "All stages over one scene (stereo pair -> cloud -> poses -> grasps -> reach)",
    [](CLI::App& app) -> RunFn {
      auto args = std::make_shared<RunArgs>();
      app.add_option("scene", args->scene, "Scene file (ugrasp.scene/1) with a recorded pair")
          ->required();
      app.add_option("-o,--output", args->output,
                     "Output directory, created or updated (ugrasp-run)");
      app.add_option("--config", args->config,
                     "YAML of extra options per stage: {estimate: {sigma: 0.004}, ...}");
      app.add_option("--cloud", args->cloud,
                     "Use this cloud (.ply/.pcd/.xyz, world frame) instead of the stereo pair");
      app.add_option("--seed", args->seed, "Random seed passed to every stage");
      app.add_option("--threads", args->threads, "Worker threads, 0 = all cores (0)");
      app.add_flag("--no-pictures", args->no_pictures, "Do not draw the pictures");
      return [args] { return run_all(*args); };  // a copy: run_all makes paths absolute
    },
    90);

}  // namespace
}  // namespace ugrasp::cli
