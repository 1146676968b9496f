// `ugrasp fk`: forward kinematics of one chain of a robot model (docs/design.md "Command line").
//
//   ugrasp fk [--robot FILE] --chain NAME --joints Q1,... [--degrees] [--all]
//             [--clamp | --ignore-limits] [-o FILE]
//
// Prints {"position": [x,y,z], "orientation": [w,x,y,z]} of the chain's tip (the palm for an arm,
// the camera optical frame for an eye, the fingertip in the palm frame for "<hand>.<finger>"),
// and with --all every link frame. Joints outside their box are an error (exit 2) naming the
// joint, unless --clamp (clamp them, warn on stderr) or --ignore-limits (use them as given, warn).
// Violated linear constraints (the iCub's shoulder/forearm constraints, coupled link limits) only
// warn: the pose is still defined.
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.hpp"
#include "robot_options.hpp"
#include "ugrasp/io/json.hpp"
#include "ugrasp/io/output_file.hpp"

namespace ugrasp::cli {
namespace {

struct FkArgs {
  std::string robot, chain, joints, output;
  bool degrees = false, all = false, clamp = false, ignore_limits = false;
};

int run_fk(const FkArgs& a) {
  if (a.clamp && a.ignore_limits)
    throw InputError("--clamp", "and --ignore-limits exclude each other");
  const robot::RobotModel model = load_robot(a.robot);
  const robot::KinematicChain& chain = model.chain(a.chain);
  robot::JointVector q = parse_joints(a.joints, chain, a.degrees, "--joints");
  const std::vector<double> typed = io::parse_numbers(a.joints, -1, "--joints");

  nlohmann::json warnings = nlohmann::json::array();
  for (int j = 0; j < chain.num_joints(); ++j) {
    const std::string msg = joint_outside_limits(chain, q, j, a.degrees);
    if (msg.empty()) continue;
    if (a.ignore_limits) {
      std::cerr << "ugrasp fk: warning: " << msg << "; used as given (--ignore-limits)\n";
      warnings.push_back(msg + "; used as given");
      continue;
    }
    if (!a.clamp)
      throw InputError("--joints", msg + " (use --clamp to clamp, --ignore-limits to use it)");
    std::cerr << "ugrasp fk: warning: " << msg << "; clamped\n";
    warnings.push_back(msg + "; clamped");
  }
  if (!a.ignore_limits) q = chain.clamp(q);
  for (const auto& c : chain.all_constraints()) {
    const double s = c.coefficients.dot(q);
    if (s >= c.min - 1e-9 && s <= c.max + 1e-9) continue;
    const std::string msg = "constraint " + c.name + " is violated by " +
                            format_angle(std::max(c.min - s, s - c.max), a.degrees);
    std::cerr << "ugrasp fk: warning: " << msg << "\n";
    warnings.push_back(msg);
  }

  robot::FrameList frames;
  chain.frames(q, frames);
  nlohmann::json out = io::pose_to_json(Pose::from_isometry(frames.back()));
  out["format"] = "ugrasp.fk/1";
  out["robot"] = model.file;
  out["chain"] = a.chain;
  out["reference_frame"] = a.chain.find('.') == std::string::npos ? "root" : "palm";
  out["angle_unit"] = a.degrees ? "deg" : "rad";
  nlohmann::json joints = nlohmann::json::array();
  for (int j = 0; j < chain.num_joints(); ++j)  // echo typed values unless clamped
    joints.push_back(q[j] == typed[j] * (a.degrees ? kDegree : 1.0) ? typed[j]
                     : a.degrees                                    ? q[j] / kDegree
                                                                    : q[j]);
  out["joints"] = joints;
  if (a.all) {
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t k = 0; k < frames.size(); ++k) {
      nlohmann::json f = io::pose_to_json(Pose::from_isometry(frames[k]));
      f["name"] = k == 0                   ? std::string("base")
                  : k + 1 == frames.size() ? std::string("tip")
                                           : chain.links()[k - 1].name;
      list.push_back(f);
    }
    out["frames"] = list;
  }
  if (!warnings.empty()) out["warnings"] = warnings;
  io::write_output(a.output, out.dump(2) + "\n");
  return 0;
}

CommandRegistration reg_fk(
    "fk", "Forward kinematics: the tip pose of a robot chain for given joints",
    [](CLI::App& app) -> RunFn {
      auto args = std::make_shared<FkArgs>();
      app.add_option("--robot", args->robot,
                     "Robot model YAML (default: the bundled data/robots/icub.yaml)");
      app.add_option("--chain", args->chain,
                     "Chain name (right_arm, left_arm, right_eye, left_eye, *_v1, or "
                     "<hand>.<finger> such as right_hand.index)")
          ->required();
      app.add_option("--joints", args->joints, "Comma-separated joint values, chain order")
          ->required()
          ->allow_extra_args(false);
      app.add_flag("--degrees", args->degrees, "Joint values in degrees (default radians)");
      app.add_flag("--all", args->all, "Also print every link frame");
      app.add_flag("--clamp", args->clamp,
                   "Clamp joints outside their limits (with a warning) instead of failing");
      app.add_flag("--ignore-limits", args->ignore_limits,
                   "Use joints outside their limits as given (with a warning), e.g. the all-zero "
                   "reference posture of the iCub arm (elbow 0 < 5.5 deg)");
      app.add_option("-o,--output", args->output, "Write the JSON here (default stdout)");
      return [args] { return run_fk(*args); };
    },
    40);

}  // namespace
}  // namespace ugrasp::cli
