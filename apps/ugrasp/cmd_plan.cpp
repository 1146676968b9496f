// `ugrasp plan`: the reaching motion to the chosen grasp on the uncertainty-aware cost of paper
// §4.2, Eq. (10) (include/ugrasp/plan/reach_planner.hpp, docs/plan.md).
//
//   ugrasp plan --scene scene.yaml --particles particles.json --grasps grasps.json
//               [--planner bitrrt|ompl-bitrrt|rrtconnect] [--time-limit S] [--max-grasps N]
//               [--seed K] [--threads T] [-o path.json]
//
// Everything is read and checked before planning; bad input exits 2 naming the file and field.
// The grasps are tried best first, each searched in its share of the time limit; exit 3 when
// none of them is reached. When no grasp has a valid pre-grasp no output file is written; when
// the searches ran out of time, path.json lists the grasps tried with "time_limit_reached":
// true and no waypoints.
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "command.hpp"
#include "grasp_common.hpp"
#include "grasps_file.hpp"
#include "ugrasp/estimate/particles_file.hpp"
#include "ugrasp/io/output_file.hpp"
#include "ugrasp/io/parse.hpp"
#include "ugrasp/io/shape_spec.hpp"
#include "ugrasp/plan/reach_planner.hpp"

namespace ugrasp::cli {
namespace {

// The options as typed; empty = the library's default (plan::ReachPlannerOptions). Ranges are
// checked once, by plan_reach ("plan options: <field>: ...").
struct PlanArgs {
  std::string scene, particles, grasps, output;
  std::string planner = "bitrrt";
  std::string time_limit, seed, representatives, shortcuts, pregrasp_distance, clearance,
      resolution, range, nfail_max, init_temperature, max_grasps, threads;
};

std::string def(double v) { return "default " + ugrasp::detail::format_number(v); }

plan::ReachPlannerOptions options_from(const PlanArgs& a) {
  plan::ReachPlannerOptions o;
  if (a.planner == "bitrrt")
    o.planner = plan::PlannerKind::kBiTrrt;
  else if (a.planner == "ompl-bitrrt")
    o.planner = plan::PlannerKind::kOmplBiTrrt;
  else if (a.planner == "rrtconnect")
    o.planner = plan::PlannerKind::kRrtConnect;
  else
    throw InputError("--planner",
                     "must be bitrrt, ompl-bitrrt or rrtconnect (got '" + a.planner + "')");
  const auto number = [](const std::string& text, double& out, const char* what) {
    if (!text.empty()) out = io::parse_number(text, what);
  };
  number(a.time_limit, o.time_limit, "--time-limit");
  if (!a.max_grasps.empty())
    o.max_grasps = int(io::parse_count(a.max_grasps, 1, 1000, "--max-grasps"));
  if (!a.threads.empty()) o.threads = unsigned(io::parse_count(a.threads, 0, 1024, "--threads"));
  if (!a.seed.empty()) o.seed = std::uint32_t(io::parse_count(a.seed, 0, UINT32_MAX, "--seed"));
  if (!a.representatives.empty())
    o.representatives.count =
        int(io::parse_count(a.representatives, 1, 100000, "--representatives"));
  if (!a.shortcuts.empty())
    o.shortcut_attempts = int(io::parse_count(a.shortcuts, 0, 100000, "--shortcuts"));
  number(a.pregrasp_distance, o.pregrasp_distance, "--pregrasp-distance");
  number(a.clearance, o.clearance, "--clearance");
  number(a.resolution, o.validity_resolution, "--resolution");
  number(a.range, o.range, "--range");
  if (!a.nfail_max.empty())
    o.bitrrt.nfail_max = int(io::parse_count(a.nfail_max, 1, 1000000, "--nfail-max"));
  number(a.init_temperature, o.bitrrt.init_temperature, "--init-temperature");
  return o;
}

// The object: the scene's, else the one the particles were estimated for; both must agree.
AnyShape object_shape(const io::Scene& scene, const estimate::ParticleFile& pf) {
  if (!scene.object.empty()) {
    AnyShape s = io::load_shape(scene.object, scene.path + ": object");
    estimate::check_particles_shape(pf, describe(s), scene.path + ": object");
    return s;
  }
  const std::string spec =
      pf.shape_description.rfind("mesh:", 0) == 0 ? pf.shape : pf.shape_description;
  AnyShape s = io::load_shape(spec, pf.path + ": parameters.shape");
  estimate::check_particles_shape(pf, describe(s), pf.path + ": parameters.shape");
  return s;
}

ordered_json stats_json(const plan::PathStats& s) {
  return {{"max_cost", s.max_cost},
          {"mean_cost", s.mean_cost},
          {"work", s.work},
          {"length", s.length},
          {"min_obstacle_clearance", s.min_obstacle_clearance},
          {"min_object_clearance", s.min_object_clearance},
          {"min_hypotheses_clearance", s.min_hypotheses_clearance}};
}

// `g` is the grasp reached; null when the time limit bound before any was (no waypoints).
ordered_json path_json(const plan::ReachPath& r, const PlanArgs& a,
                       const plan::ReachPlannerOptions& o, const plan::GraspTarget* g,
                       const std::string& shape) {
  ordered_json j;
  j["format"] = "ugrasp.path/1";
  j["time_limit_reached"] = g == nullptr;
  j["parameters"] = {{"scene", a.scene},
                     {"particles", a.particles},
                     {"grasps", a.grasps},
                     {"shape", shape},
                     {"planner", plan::to_string(o.planner)},
                     {"time_limit", o.time_limit},
                     {"max_grasps", o.max_grasps},
                     {"seed", o.seed},
                     {"range", o.range},
                     {"validity_resolution", o.validity_resolution},
                     {"validity_step", o.validity_resolution * r.extent},
                     {"clearance", o.clearance},
                     {"pregrasp_distance", o.pregrasp_distance},
                     {"pregrasp_solutions", o.pregrasp_solutions},
                     {"approach_max_deviation", o.approach_max_deviation},
                     {"shortcut_attempts", o.shortcut_attempts},
                     {"cost_step", o.cost_step},
                     {"min_distance", o.cost.min_distance},
                     {"self_collision_frame_gap", o.cost.self_collision_frame_gap},
                     {"representatives", o.representatives.count},
                     {"representatives_seed", o.representatives.seed},
                     {"bitrrt",
                      {{"nfail_max", o.bitrrt.nfail_max},
                       {"temp_change_factor", std::log(2.0) / o.bitrrt.nfail_max},
                       {"init_temperature", o.bitrrt.init_temperature},
                       {"frontier_threshold", o.bitrrt.frontier_threshold},
                       {"frontier_node_ratio", o.bitrrt.frontier_node_ratio},
                       {"cost_threshold", std::isfinite(o.bitrrt.cost_threshold)
                                              ? ordered_json(o.bitrrt.cost_threshold)
                                              : ordered_json(nullptr)}}}};
  if (g) {
    j["grasp_index"] = r.grasp_index;
    j["grasp"] = {{"hand_pose", pose_json(g->palm)},
                  {"approach", vec_json(g->approach)},
                  {"arm_joints", joints_json(g->arm_joints)}};
  } else {
    j["grasp_index"] = nullptr;
    j["grasp"] = nullptr;
  }
  j["skipped_grasps"] = r.skipped;
  ordered_json tried = ordered_json::array();
  for (const auto& t : r.attempts)
    tried.push_back({{"index", t.index},
                     {"goal_states", t.goal_states},
                     {"time_share", t.time_share},
                     {"planning_seconds", t.planning_seconds},
                     {"reached", t.reached},
                     {"outcome", t.outcome}});
  j["grasps_tried"] = tried;
  j["goal_states"] = r.goal_states;
  j["representatives"] = r.representatives;
  j["pregrasp_waypoint"] = r.pregrasp_waypoint;
  ordered_json w = ordered_json::array();
  for (const auto& p : r.waypoints)
    w.push_back({{"joints", joints_json(p.q)},
                 {"cost", p.cost},
                 {"obstacle_clearance", p.obstacle_clearance},
                 {"object_clearance", p.object_clearance},
                 {"hypotheses_clearance", p.hypotheses_clearance},
                 {"approach", p.approach}});
  j["waypoints"] = w;
  j["path"] = stats_json(r.stats);
  j["path"]["approach_length"] = r.approach_length;
  j["planner_path"] = stats_json(r.raw_stats);
  j["planner_path"]["states"] = r.raw_states;
  j["shortcuts"] = {{"tried", r.shortcuts_tried}, {"accepted", r.shortcuts_accepted}};
  if (r.tree.valid)
    j["search"] = {{"iterations", r.tree.iterations},
                   {"start_nodes", r.tree.start_nodes},
                   {"goal_nodes", r.tree.goal_nodes},
                   {"transition_tests", r.tree.transition_tests},
                   {"transition_failures", r.tree.transition_failures},
                   {"uphill_accepted", r.tree.uphill_accepted},
                   {"final_temperature", r.tree.final_temperature},
                   {"min_temperature", r.tree.min_temperature},
                   {"max_temperature", r.tree.max_temperature}};
  j["timing"] = {{"planning_seconds", r.planning_seconds},
                 {"postprocess_seconds", r.postprocess_seconds},
                 {"total_seconds", r.total_seconds},
                 {"cost_calls", r.cost_calls},
                 {"cost_seconds", r.cost_seconds},
                 {"microseconds_per_cost_call",
                  r.cost_calls ? 1e6 * r.cost_seconds / double(r.cost_calls) : 0.0}};
  return j;
}

int run_plan(const PlanArgs& a) {
  // 1. Options, before any file is read.
  const plan::ReachPlannerOptions o = options_from(a);
  io::check_output_path(a.output.empty() || a.output == "-" ? "" : a.output);

  // 2. Inputs.
  const io::Scene scene = io::load_scene_file(a.scene);
  const SceneRobot robot = scene_robot(scene);
  const estimate::ParticleFile pf = estimate::read_particles_file(a.particles);
  const AnyShape shape = object_shape(scene, pf);
  const std::vector<plan::GraspTarget> grasps = read_grasps(a.grasps);
  if (scene.start_joints.empty())
    throw InputError(scene.path, "start_joints: missing (the reach starts there)");

  // 3. Plan.
  const plan::ReachProblem pb{.robot = &robot.model,
                              .arm_chain = robot.chain,
                              .hand = robot.hand,
                              .object = shape,
                              .particles = pf.particles,
                              .environment = scene_environment(scene),
                              .start_joints = scene.start_joints,
                              .grasps = grasps,
                              .start_source = scene.path,
                              .grasps_source = a.grasps};
  plan::ReachPath path;
  try {
    path = plan::plan_reach(pb, o);
  } catch (const plan::ReachNotFound& e) {
    if (!e.time_limit_reached()) throw;  // no grasp had a valid goal: more time cannot help
    // Every search ran out of its time share: write the grasps tried, no waypoints, exit 3.
    io::write_output(a.output, path_json(e.tried(), a, o, nullptr, describe(shape)).dump(1) + "\n");
    throw NoSolution("the time limit (" + ugrasp::detail::format_number(o.time_limit) +
                     " s) bound before any grasp was reached; the output lists the grasps tried "
                     "(time_limit_reached): " +
                     e.what());
  }

  // 4. Output.
  const std::string text =
      path_json(path, a, o, &grasps[std::size_t(path.grasp_index)], describe(shape)).dump(1) + "\n";
  io::write_output(a.output, text);
  return 0;
}

CommandRegistration reg_plan(
    "plan", "Plan the reach to the chosen grasp away from the object's possible poses (Eq. 10)",
    [](CLI::App& app) -> RunFn {
      auto args = std::make_shared<PlanArgs>();
      const plan::ReachPlannerOptions d;
      app.add_option("--scene", args->scene,
                     "Scene YAML (robot, arm, start_joints, table, obstacles)")
          ->required();
      app.add_option("--particles", args->particles, "particles.json of ugrasp estimate")
          ->required();
      app.add_option("--grasps", args->grasps, "grasps.json of ugrasp grasp (best first)")
          ->required();
      app.add_option(
          "--planner", args->planner,
          "bitrrt (cost-aware, the paper's), ompl-bitrrt (OMPL's, goal tree tested along the "
          "path) or rrtconnect (cost-blind baseline)");
      app.add_option("--time-limit", args->time_limit,
                     "Planning time limit, s in (0, 3600]; " + def(d.time_limit));
      app.add_option("--max-grasps", args->max_grasps,
                     "Grasps searched at most, best first, each in the time left / the searches "
                     "still allowed, [1, 1000]; " +
                         def(d.max_grasps));
      app.add_option("--threads", args->threads,
                     "Threads for the goals' IK and the waypoints' distances (the search is "
                     "single threaded; the path does not depend on it), 0 = all cores; " +
                         def(d.threads));
      app.add_option("--seed", args->seed,
                     "Seed of the planner's samplers and the shortcutting; " + def(d.seed));
      app.add_option(
          "--representatives", args->representatives,
          "Object-pose hypotheses K in the cost, [1, 100000]; " + def(d.representatives.count));
      app.add_option("--shortcuts", args->shortcuts,
                     "Cost-aware shortcut attempts, 0 = none; " + def(d.shortcut_attempts));
      app.add_option(
          "--pregrasp-distance", args->pregrasp_distance,
          "Pre-grasp distance back along the approach, m in [0, 0.3]; " + def(d.pregrasp_distance));
      app.add_option(
          "--clearance", args->clearance,
          "Smallest allowed distance to obstacles and between links, m; " + def(d.clearance));
      app.add_option("--resolution", args->resolution,
                     "Motion checks per fraction of the joint space's extent, (0, 0.1]; " +
                         def(d.validity_resolution));
      app.add_option("--range", args->range,
                     "Largest tree step, rad, 0 = OMPL's automatic; " + def(d.range));
      app.add_option(
          "--nfail-max", args->nfail_max,
          "BiTRRT: failures per temperature doubling (paper: 150); " + def(d.bitrrt.nfail_max));
      app.add_option("--init-temperature", args->init_temperature,
                     "BiTRRT: initial temperature; " + def(d.bitrrt.init_temperature));
      app.add_option("-o,--output", args->output, "path.json (default: stdout)");
      return [args] { return run_plan(*args); };
    },
    45);

}  // namespace
}  // namespace ugrasp::cli
