// `ugrasp eval`: the paper's comparison (§5.2, §5.5) as a seeded, shardable benchmark
// (include/ugrasp/eval/*.hpp, docs/eval.md). Robust (Eq. 7 over the particles) against two
// single estimates -- best-particle (the best grasp at the best particle) and icp (the best grasp
// at the pose ICP registers from the cloud's barycentre) -- on the same synthetic scenes, each
// method's top grasp executed at the true pose. With --stereo the clouds come from rendered stereo
// pairs through the perception chain (eval/stereo_scene.hpp) instead of synth.
//
//   ugrasp eval [--scenes N] [--seed K] [--objects box,glue_stick,ball,horse]
//               [--representatives K] [--stereo] [--shard K/N] [--threads T] -o DIR
//   ugrasp eval --merge DIR... -o DIR
//
// All options are checked before any scene is evaluated; bad input exits 2 naming the option or
// file.
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "robot_options.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/eval/results.hpp"
#include "ugrasp/io/parse.hpp"

namespace ugrasp::cli {
namespace {

struct EvalArgs {
  std::string scenes = "200", seed = "2014", objects = "box,glue_stick,ball,horse";
  std::string representatives = "100", shard = "1/1", threads = "0", output;
  std::vector<std::string> merge;
  bool quiet = false, stereo = false;
};

std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string canonical_command(const eval::RunParameters& p, eval::Shard shard) {
  std::string objects;
  for (const auto& n : p.objects) objects += (objects.empty() ? "" : ",") + n;
  std::string c = "ugrasp eval --scenes " + std::to_string(p.scenes) + " --seed " +
                  std::to_string(p.seed) + " --objects " + objects + " --representatives " +
                  std::to_string(p.options.representatives);
  if (p.options.stereo) c += " --stereo";
  if (shard.n > 1) c += " --shard " + std::to_string(shard.k) + "/" + std::to_string(shard.n);
  return c;
}

std::string verdict(const eval::MethodOutcome& m) {
  return !m.has_grasp ? "no grasp" : m.success ? "success" : m.failed;
}

int run_merge(const EvalArgs& a) {
  std::vector<eval::EvalRun> runs;
  for (const std::string& d : a.merge) runs.push_back(eval::read_run(d));
  const eval::EvalRun merged = eval::merge_runs(runs, a.merge);
  // The run's own command, then which shards were merged (not the directories: they are local).
  std::string command = canonical_command(merged.parameters, {}) + " --shard K/" +
                        std::to_string(merged.shard_count) + " for K in";
  for (int k : merged.shards) command += " " + std::to_string(k);
  command += ", then ugrasp eval --merge";
  eval::write_run(merged, a.output, command);
  std::cerr << "merged " << merged.rows.size() << " scenes (shards";
  for (int k : merged.shards) std::cerr << " " << k;
  std::cerr << " of " << merged.shard_count << ") into " << a.output << "\n";
  return 0;
}

int run_eval(const EvalArgs& a, bool merge_given, const std::vector<std::string>& given) {
  if (merge_given) {
    for (const std::string& opt : given)
      throw InputError(opt, "cannot be combined with --merge (the runs' own parameters are used)");
    return run_merge(a);
  }
  // 1. Options, before anything is read.
  eval::RunParameters p;
  p.scenes = int(io::parse_count(a.scenes, 1, 10000000, "--scenes"));
  p.seed = io::parse_count(a.seed, 0, UINT64_MAX, "--seed");
  p.objects = split_names(a.objects);
  p.options.representatives =
      int(io::parse_count(a.representatives, 1, 100000, "--representatives"));
  p.options.threads = unsigned(io::parse_count(a.threads, 0, 1024, "--threads"));
  p.options.stereo = a.stereo;
  const eval::Shard shard = eval::parse_shard(a.shard, "--shard");
  eval::validate(p.options);

  // 2. The robot and the objects (bundled with the robot model).
  const robot::RobotModel model = load_robot("");
  const std::filesystem::path data =
      std::filesystem::path(default_robot_path()).parent_path().parent_path();
  eval::EvalContext ctx;
  ctx.robot = &model;
  ctx.objects = eval::load_eval_objects((data / "objects").string(), p.objects);

  // 3. The shard's scenes, in index order.
  eval::EvalRun run;
  run.parameters = p;
  run.shard_count = shard.n;
  run.shards = {shard.k};
  int todo = 0;
  for (int i = 0; i < p.scenes; ++i) todo += eval::in_shard(i, shard);
  for (int i = 0; i < p.scenes; ++i) {
    if (!eval::in_shard(i, shard)) continue;
    const eval::Scene scene = eval::make_eval_scene(ctx, p.seed, i, p.options);
    run.rows.push_back(eval::evaluate_scene(ctx, scene, p.options));
    if (!a.quiet) {
      const eval::SceneRow& r = run.rows.back();
      std::cerr << "[" << run.rows.size() << "/" << todo << "] scene " << i << " " << r.object
                << " " << r.points << " pts: ";
      if (r.too_few_points)
        std::cerr << "too few points\n";
      else
        std::cerr << "robust " << verdict(r.methods[eval::kRobust]) << ", best-particle "
                  << verdict(r.methods[eval::kBestParticle]) << ", icp "
                  << verdict(r.methods[eval::kIcp]) << "\n";
    }
  }
  eval::write_run(run, a.output, canonical_command(p, shard));
  return 0;
}

CommandRegistration reg_eval(
    "eval",
    "Robust (Eq. 7) vs best-particle and ICP grasping on seeded synthetic (or, --stereo, "
    "rendered stereo) scenes, executed at the true pose; shardable (--shard K/N, --merge)",
    [](CLI::App& app) -> RunFn {
      auto args = std::make_shared<EvalArgs>();
      auto* scenes = app.add_option("--scenes", args->scenes, "Scenes before sharding, >= 1 (200)");
      auto* seed = app.add_option("--seed", args->seed, "Seed of the scenes (2014)");
      auto* objects = app.add_option("--objects", args->objects,
                                     "Comma-separated among box,glue_stick,ball,horse (all four)");
      auto* reps = app.add_option("--representatives", args->representatives,
                                  "K of Eq. 7, in [1, 100000] (100)");
      auto* shard = app.add_option("--shard", args->shard,
                                   "Run the K-th of N disjoint parts: scenes with index % N == "
                                   "K - 1 (1/1)");
      auto* threads =
          app.add_option("--threads", args->threads, "Worker threads, 0 = all cores (0)");
      auto* merge = app.add_option("--merge", args->merge,
                                   "Merge the output directories of shards of one run");
      auto* stereo = app.add_flag("--stereo", args->stereo,
                                  "Clouds from rendered stereo pairs through the perception chain "
                                  "(segmentation on) instead of synthetic ones");
      app.add_flag("--quiet", args->quiet, "No progress lines on stderr");
      app.add_option("-o,--output", args->output, "Output directory")->required();
      return [=] {
        std::vector<std::string> given;
        for (CLI::Option* o : {scenes, seed, objects, reps, shard, threads, stereo})
          if (o->count()) given.push_back(o->get_name());
        return run_eval(*args, merge->count() > 0, given);
      };
    },
    90);

}  // namespace
}  // namespace ugrasp::cli
