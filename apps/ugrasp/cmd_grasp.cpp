// `ugrasp grasp`: the hand pose most likely to succeed for what is known of the object's pose
// (paper §4.1; include/ugrasp/grasp/grasp_planner.hpp, docs/grasp.md), and `ugrasp grasp-check`:
// p(S | T, X) for one hand pose at one object pose (Eq. 8).
//
//   ugrasp grasp --shape SPEC --particles particles.json --scene scene.yaml
//                [--mode robust|best-particle] [--representatives K] [--time-limit S]
//                [--threads T] [-o grasps.json]
//   ugrasp grasp-check --shape SPEC --object-pose X,Y,Z,QW,QX,QY,QZ --hand-pose X,Y,Z,QW,QX,QY,QZ
//                [--scene scene.yaml]
//
// Everything is read and checked before any simulation; bad input exits 2 naming the file and
// field, no reachable collision-free hand pose exits 3 with the counts, and no output file is
// written then. With --time-limit the candidates are examined in blocks until the time is
// spent: grasps.json holds the grasps found so far with "time_limit_reached": true (and
// counts.not_examined), and the exit code is 3.
#include <cstdint>
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "grasp_common.hpp"
#include "ugrasp/estimate/particles_file.hpp"
#include "ugrasp/grasp/grasp_planner.hpp"
#include "ugrasp/io/output_file.hpp"
#include "ugrasp/io/parse.hpp"
#include "ugrasp/io/shape_spec.hpp"

namespace ugrasp::cli {
namespace {

struct GraspArgs {
  std::string shape, particles, scene, output;
  std::string mode = "robust";
  std::string representatives = "200", threads = "0", seed = "1", time_limit;
  SimulationArgs simulation;
};

ordered_json plan_json(const grasp::GraspPlan& plan, const GraspArgs& a,
                       const grasp::GraspPlannerOptions& o, const estimate::ParticleFile& pf,
                       const robot::Hand& hand, const std::string& shape_description) {
  ordered_json j;
  j["format"] = "ugrasp.grasps/1";
  const auto& sim = o.simulation;
  j["parameters"] = {{"shape", a.shape},
                     {"shape_description", shape_description},
                     {"particles", a.particles},
                     {"scene", a.scene},
                     {"mode", grasp::to_string(o.mode)},
                     {"hand", hand.name()},
                     {"hand_poses",
                      {{"rolls", o.poses.rolls},
                       {"standoffs", o.poses.standoffs},
                       {"lateral_offsets", o.poses.lateral_offsets},
                       {"radial_directions", o.poses.radial_directions}}},
                     {"simulation",
                      {{"s_tolerance", sim.s_tolerance},
                       {"contact_distance", sim.contact_distance},
                       {"penetration_tolerance", sim.penetration_tolerance},
                       {"timing_window", sim.timing_window},
                       {"mu", sim.friction.mu},
                       {"cone_edges", sim.friction.cone_edges},
                       {"soft_finger", sim.friction.soft_finger},
                       {"closing", grasp::to_string(sim.closing)}}},
                     {"ik", {{"solutions", o.ik.solutions}, {"max_attempts", o.ik.max_attempts}}},
                     {"clearance", o.clearance},
                     {"time_limit", o.time_limit},
                     {"threads", o.threads}};
  j["counts"] = {{"sampled", plan.counts.sampled},
                 {"unreachable", plan.counts.unreachable},
                 {"colliding", plan.counts.colliding},
                 {"scored", plan.counts.scored},
                 {"not_examined", plan.counts.not_examined}};
  j["time_limit_reached"] = plan.time_limit_reached;
  const auto& r = plan.representatives;
  j["reduction"] = {{"method", o.mode == grasp::ScoreMode::kRobust
                                   ? "stratified resampling along a 6-D Hilbert order"
                                   : "best particle only"},
                    {"input_particles", r.input_particles},
                    {"input_ess", r.input_ess},
                    {"representatives", r.poses.size()},
                    {"strata", r.strata},
                    {"seed", o.representatives.seed},
                    {"exact", r.exact},
                    {"score_error_std_bound", r.error_std_bound}};
  j["most_likely"] = pose_json(plan.most_likely);
  j["ready_to_grasp"] = pf.ready_to_grasp;
  ordered_json grasps = ordered_json::array();
  for (const auto& g : plan.grasps) {
    ordered_json e;
    e["hand_pose"] = pose_json(g.pose.palm);
    e["approach"] = vec_json(g.pose.approach);
    e["score"] = g.score;
    e["successes"] = g.successes;
    e["arm_joints"] = joints_json(g.arm_joints);
    e["direction"] = g.pose.direction;
    e["roll"] = g.pose.roll;
    e["standoff"] = g.pose.standoff;
    e["lateral"] = g.pose.lateral;
    e["at_most_likely"] = outcome_json(g.at_best, hand);
    grasps.push_back(std::move(e));
  }
  j["grasps"] = grasps;
  j["timing"] = {{"seconds", plan.seconds}};
  return j;
}

int run_grasp(const GraspArgs& a) {
  // 1. Options, before any file is read.
  grasp::GraspPlannerOptions o;
  if (a.mode == "robust")
    o.mode = grasp::ScoreMode::kRobust;
  else if (a.mode == "best-particle")
    o.mode = grasp::ScoreMode::kBestParticle;
  else
    throw InputError("--mode", "must be robust or best-particle (got '" + a.mode + "')");
  o.representatives.count =
      static_cast<int>(io::parse_count(a.representatives, 1, 100000, "--representatives"));
  o.threads = static_cast<unsigned>(io::parse_count(a.threads, 0, 1024, "--threads"));
  o.representatives.seed = io::parse_count(a.seed, 0, UINT64_MAX, "--seed");
  o.simulation = a.simulation.resolve();
  if (!a.time_limit.empty()) {
    o.time_limit = io::parse_number(a.time_limit, "--time-limit");
    if (!(o.time_limit > 0.0 && o.time_limit <= 86400.0))
      throw InputError("--time-limit", "must be a positive number of seconds, at most 86400 (got " +
                                           a.time_limit + ")");
  }
  io::check_output_path(a.output.empty() || a.output == "-" ? "" : a.output);

  // 2. Inputs: scene (robot, arm, table), shape, particles and their shape echo.
  const io::Scene scene = io::load_scene_file(a.scene);
  const SceneRobot robot = scene_robot(scene);
  const AnyShape shape = io::load_shape(a.shape, "--shape");
  const estimate::ParticleFile pf = estimate::read_particles_file(a.particles);
  estimate::check_particles_shape(pf, describe(shape), "--shape");
  const robot::KinematicChain& chain = robot.model.chain(robot.chain);
  if (!scene.start_joints.empty() && int(scene.start_joints.size()) != chain.num_joints())
    throw InputError(scene.path, "start_joints: chain " + chain.name() + " takes " +
                                     std::to_string(chain.num_joints()) + " values, got " +
                                     std::to_string(scene.start_joints.size()));

  // 3. Plan.
  const grasp::GraspProblem pb{.robot = &robot.model,
                               .arm_chain = robot.chain,
                               .hand = robot.hand,
                               .object = shape,
                               .particles = pf.particles,
                               .most_likely = pf.best.pose,
                               .environment = scene_environment(scene),
                               .start_joints = scene.start_joints};
  const grasp::GraspPlan plan = grasp::plan_grasps(pb, o);
  if (plan.counts.scored == 0 && !plan.time_limit_reached)
    throw NoSolution("no reachable, collision-free hand pose: sampled " +
                     std::to_string(plan.counts.sampled) + ", unreachable " +
                     std::to_string(plan.counts.unreachable) + ", colliding " +
                     std::to_string(plan.counts.colliding));

  // 4. Output.
  const std::string text =
      plan_json(plan, a, o, pf, robot.model.hand(robot.hand), describe(shape)).dump(1) + "\n";
  io::write_output(a.output, text);
  if (plan.time_limit_reached)  // exit 3, the file written
    throw NoSolution(
        "the time limit (" + a.time_limit + " s) bound with " +
        std::to_string(plan.counts.not_examined) + " of " + std::to_string(plan.counts.sampled) +
        " hand poses not examined: the output holds the " + std::to_string(plan.grasps.size()) +
        " grasps found so far (time_limit_reached)");
  return 0;
}

struct CheckArgs {
  std::string shape, object_pose, hand_pose, scene, output;
  SimulationArgs simulation;
};

int run_grasp_check(const CheckArgs& a) {
  const Pose object = io::parse_pose(a.object_pose, "--object-pose");
  const Pose palm = io::parse_pose(a.hand_pose, "--hand-pose");
  const grasp::SimulationOptions options = a.simulation.resolve();
  io::check_output_path(a.output.empty() || a.output == "-" ? "" : a.output);
  const AnyShape shape = io::load_shape(a.shape, "--shape");
  std::vector<grasp::EnvironmentBox> env;
  robot::RobotModel model;
  std::string hand_name = "right_hand";
  if (!a.scene.empty()) {
    const io::Scene scene = io::load_scene_file(a.scene);
    SceneRobot r = scene_robot(scene);
    model = std::move(r.model);
    hand_name = r.hand;
    env = scene_environment(scene);
  } else {
    model = load_robot("");
    const robot::Hand* h = model.find_hand(hand_name);
    if (!h || !h->grasp())
      throw InputError(model.file, "hands." + hand_name + ".grasp: missing (give --scene)");
  }
  const robot::Hand& hand = model.hand(hand_name);
  const grasp::GraspSimulator sim(hand, shape, env, options);
  const grasp::GraspOutcome outcome = sim.simulate(palm, object);
  ordered_json j;
  j["format"] = "ugrasp.grasp_check/1";
  j["shape"] = describe(shape);
  j["object_pose"] = pose_json(object);
  j["hand_pose"] = pose_json(palm);
  j["hand"] = hand.name();
  const ordered_json result = outcome_json(outcome, hand);
  j.update(result);
  io::write_output(a.output, j.dump(1) + "\n");
  return 0;
}

CommandRegistration reg_grasp(
    "grasp", "Rank hand poses by their success marginalised over the pose distribution (Eq. 7)",
    [](CLI::App& app) -> RunFn {
      auto args = std::make_shared<GraspArgs>();
      app.add_option("--shape", args->shape, io::kShapeSpecSyntax)->required();
      app.add_option("--particles", args->particles, "particles.json of ugrasp estimate")
          ->required();
      app.add_option("--scene", args->scene, "Scene YAML (robot, arm, table, obstacles)")
          ->required();
      app.add_option("--mode", args->mode,
                     "robust (Eq. 7 over the particles) or best-particle (single estimate)");
      app.add_option("--representatives", args->representatives,
                     "Particles kept for Eq. 7, K in [1, 100000] (200)");
      app.add_option("--seed", args->seed, "Seed of the representatives' draws (1)");
      app.add_option("--time-limit", args->time_limit,
                     "Stop examining hand poses after this many seconds, write the grasps "
                     "found so far and exit 3 (none)");
      app.add_option("--threads", args->threads, "Worker threads, 0 = all cores (0)");
      app.add_option("-o,--output", args->output, "grasps.json (default: stdout)");
      args->simulation.add_to(app);
      return [args] { return run_grasp(*args); };
    },
    40);

CommandRegistration reg_check(
    "grasp-check", "Simulate one grasp: p(S | T, X) for a hand pose at an object pose (Eq. 8)",
    [](CLI::App& app) -> RunFn {
      auto args = std::make_shared<CheckArgs>();
      app.add_option("--shape", args->shape, io::kShapeSpecSyntax)->required();
      app.add_option("--object-pose", args->object_pose, "Object pose X,Y,Z,QW,QX,QY,QZ")
          ->required();
      app.add_option("--hand-pose", args->hand_pose, "Palm pose X,Y,Z,QW,QX,QY,QZ")->required();
      app.add_option("--scene", args->scene,
                     "Scene YAML: robot, hand (arm) and the table/obstacles (default: the "
                     "bundled iCub's right hand, no environment)");
      app.add_option("-o,--output", args->output, "Result JSON (default: stdout)");
      args->simulation.add_to(app);
      return [args] { return run_grasp_check(*args); };
    },
    41);

}  // namespace
}  // namespace ugrasp::cli
