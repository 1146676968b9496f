// `ugrasp ik`: closed-loop inverse kinematics of one chain (docs/design.md "Command line").
//
//   ugrasp ik [--robot FILE] --chain NAME --pose X,Y,Z,QW,QX,QY,QZ [--solutions K] [--seed S]
//             [--degrees] [--initial Q1,...] [--attempts N] [-o FILE]
//
// Prints {"solutions": [{"joints": [...], "position_error": m, "orientation_error": rad}, ...]}
// (joints in degrees with --degrees; errors always in m and rad), or exits 3 "unreachable" when
// no start converges within the limits (or the target is beyond the chain's reach).
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.hpp"
#include "robot_options.hpp"
#include "ugrasp/io/json.hpp"
#include "ugrasp/io/output_file.hpp"
#include "ugrasp/robot/ik.hpp"

namespace ugrasp::cli {
namespace {

struct IkArgs {
  std::string robot, chain, pose, initial, output;
  std::string solutions = "1", seed = "1";
  std::string attempts;  // empty: max(IkOptions default, 8 K)
  bool degrees = false;
};

int run_ik(const IkArgs& a) {
  const robot::RobotModel model = load_robot(a.robot);
  const robot::KinematicChain& chain = model.chain(a.chain);
  const Pose target = io::parse_pose(a.pose, "--pose");
  const int solutions = static_cast<int>(io::parse_count(a.solutions, 1, 1000, "--solutions"));
  const std::uint64_t seed = io::parse_count(a.seed, 0, UINT64_MAX, "--seed");

  robot::IkOptions opt;
  opt.solutions = solutions;
  opt.seed = seed;
  opt.max_attempts = a.attempts.empty()
                         ? std::max(opt.max_attempts, 8 * solutions)
                         : static_cast<int>(io::parse_count(a.attempts, 1, 100000, "--attempts"));
  if (!a.initial.empty()) {
    opt.initial = parse_joints(a.initial, chain, a.degrees, "--initial");
    for (int j = 0; j < chain.num_joints(); ++j) {
      const std::string outside = joint_outside_limits(chain, *opt.initial, j, a.degrees);
      if (!outside.empty()) throw InputError("--initial", outside + " of chain " + chain.name());
    }
  }
  const robot::IkResult result = robot::IkSolver(chain, opt).solve(target);
  if (!result.solved()) {
    std::ostringstream why;
    if (result.status == robot::IkStatus::kBeyondReach)
      why << "unreachable: the target is " << (target.translation - chain.reach_center()).norm()
          << " m from the base of " << chain.name() << ", which reaches at most "
          << chain.max_reach() << " m";
    else
      why << "unreachable: no joint solution within the limits of " << chain.name() << " after "
          << result.attempts << " starts";
    throw NoSolution(why.str());
  }

  nlohmann::json out;
  out["format"] = "ugrasp.ik/1";
  out["robot"] = model.file;
  out["chain"] = a.chain;
  out["target"] = io::pose_to_json(target);
  out["seed"] = seed;
  out["angle_unit"] = a.degrees ? "deg" : "rad";
  nlohmann::json names = nlohmann::json::array();
  for (const auto& j : chain.joints()) names.push_back(j.name);
  out["joint_names"] = names;
  nlohmann::json sols = nlohmann::json::array();
  for (const auto& s : result.solutions) {
    nlohmann::json joints = nlohmann::json::array();
    for (int j = 0; j < s.joints.size(); ++j)
      joints.push_back(a.degrees ? s.joints[j] / kDegree : s.joints[j]);
    sols.push_back({{"joints", joints},
                    {"position_error", s.position_error},
                    {"orientation_error", s.orientation_error}});
  }
  out["solutions"] = sols;
  out["attempts"] = result.attempts;
  if (static_cast<int>(result.solutions.size()) < solutions)
    std::cerr << "ugrasp ik: warning: found " << result.solutions.size()
              << " distinct solutions of " << solutions << " asked for\n";
  io::write_output(a.output, out.dump(2) + "\n");
  return 0;
}

CommandRegistration reg_ik(
    "ik", "Inverse kinematics: joint solutions of a robot chain for a tip pose",
    [](CLI::App& app) -> RunFn {
      auto args = std::make_shared<IkArgs>();
      app.add_option("--robot", args->robot,
                     "Robot model YAML (default: the bundled data/robots/icub.yaml)");
      app.add_option("--chain", args->chain, "Chain name (right_arm, left_arm, ...)")->required();
      app.add_option("--pose", args->pose, "Tip pose X,Y,Z,QW,QX,QY,QZ (m; quaternion normalised)")
          ->required();
      app.add_option("--solutions", args->solutions, "Distinct solutions wanted (default 1)");
      app.add_option("--seed", args->seed, "Seed of the random restarts (default 1)");
      app.add_option("--initial", args->initial, "First start, comma-separated joints");
      app.add_option("--attempts", args->attempts, "Starts tried at most (default max(48, 8 K))");
      app.add_flag("--degrees", args->degrees, "Joint values in degrees (default radians)");
      app.add_option("-o,--output", args->output, "Write the JSON here (default stdout)");
      return [args] { return run_ik(*args); };
    },
    41);

}  // namespace
}  // namespace ugrasp::cli
