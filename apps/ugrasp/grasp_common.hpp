// Shared by `ugrasp grasp` and `ugrasp grasp-check`: the scene's robot, hand and environment, and
// the JSON of a simulated grasp. Included only by the grasp commands (nlohmann/json inside).
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "robot_options.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/grasp/grasp_simulation.hpp"
#include "ugrasp/io/json.hpp"
#include "ugrasp/io/parse.hpp"
#include "ugrasp/io/scene_file.hpp"
#include "ugrasp/robot/model.hpp"

namespace ugrasp::cli {

using ordered_json = nlohmann::ordered_json;

/// The simulation options a user may change on the command line, as typed.
struct SimulationArgs {
  std::string mu, timing_window, closing;
  bool soft_finger = false, stop_whole_finger = false;

  void add_to(CLI::App& app) {
    app.add_option("--mu", mu, "Coulomb friction coefficient, (0, 2] (0.5)");
    app.add_option("--timing-window", timing_window,
                   "Contacts within this of the first must hold the object, [0, 1] (0.05)");
    app.add_flag("--soft-finger", soft_finger, "Soft-finger contacts (torsional friction)");
    app.add_option("--closing", closing,
                   "What a touching phalanx stops: per-joint (the joints moving it; default), "
                   "per-motor (the motors moving it), whole-finger");
    app.add_flag("--stop-whole-finger", stop_whole_finger, "Same as --closing whole-finger");
  }

  /// The library defaults with what was given; out-of-range values are InputError.
  grasp::SimulationOptions resolve() const {
    grasp::SimulationOptions o;
    if (!mu.empty()) {
      o.friction.mu = io::parse_number(mu, "--mu");
      if (!(o.friction.mu > 0.0 && o.friction.mu <= 2.0))
        throw InputError("--mu", "must be in (0, 2] (got " + mu + ")");
    }
    if (!timing_window.empty()) {
      o.timing_window = io::parse_number(timing_window, "--timing-window");
      if (!(o.timing_window >= 0.0 && o.timing_window <= 1.0))
        throw InputError("--timing-window", "must be in [0, 1] (got " + timing_window + ")");
    }
    o.friction.soft_finger = soft_finger;
    if (!closing.empty()) {
      const auto c = grasp::parse_closing_model(closing);
      if (!c)
        throw InputError("--closing",
                         "must be per-joint, per-motor or whole-finger (got '" + closing + "')");
      o.closing = *c;
    }
    if (stop_whole_finger) {
      if (!closing.empty() && o.closing != grasp::ClosingModel::kWholeFinger)
        throw InputError("--stop-whole-finger", "contradicts --closing " + closing);
      o.closing = grasp::ClosingModel::kWholeFinger;
    }
    return o;
  }
};

/// The robot of a scene with its arm chain and hand, checked: the scene's `arm: right` names
/// chain "right_arm" and hand "right_hand", which must exist and the hand must have a grasp block.
struct SceneRobot {
  robot::RobotModel model;
  std::string chain, hand;
};

inline SceneRobot scene_robot(const io::Scene& scene) {
  SceneRobot r{robot::load_robot_model(scene.robot), scene.arm + "_arm", scene.arm + "_hand"};
  if (!r.model.find_chain(r.chain))
    throw InputError(scene.path,
                     "arm: '" + scene.arm + "' needs a chain '" + r.chain + "' in " + scene.robot);
  const robot::Hand* hand = r.model.find_hand(r.hand);
  if (!hand)
    throw InputError(scene.path,
                     "arm: '" + scene.arm + "' needs a hand '" + r.hand + "' in " + scene.robot);
  if (!hand->grasp())
    throw InputError(scene.robot, "hands." + r.hand +
                                      ".grasp: missing (approach, closing, centre, open, closed, "
                                      "finger_motors): this hand cannot be simulated");
  return r;
}

/// The table and the obstacles as the simulation's environment.
inline std::vector<grasp::EnvironmentBox> scene_environment(const io::Scene& scene) {
  std::vector<grasp::EnvironmentBox> env{{scene.table.name, scene.table.pose, scene.table.size}};
  for (const auto& o : scene.obstacles) env.push_back({o.name, o.pose, o.size});
  return env;
}

inline ordered_json vec_json(const Vec3& v) { return ordered_json::array({v.x(), v.y(), v.z()}); }

inline ordered_json pose_json(const Pose& p) {
  const Quat& q = p.rotation;
  return {{"position", vec_json(p.translation)},
          {"orientation", ordered_json::array({q.w(), q.x(), q.y(), q.z()})}};
}

inline ordered_json joints_json(const robot::JointVector& q) {
  ordered_json a = ordered_json::array();
  for (Eigen::Index i = 0; i < q.size(); ++i) a.push_back(q[i]);
  return a;
}

/// One simulated grasp: verdict, first failed test, contacts, ε, the fingers' stops and motors.
inline ordered_json outcome_json(const grasp::GraspOutcome& o, const robot::Hand& hand) {
  ordered_json j;
  j["success"] = o.success;
  j["failed_test"] = o.success ? nullptr : ordered_json(grasp::to_string(o.failed));
  j["epsilon"] = o.force_closure.epsilon;
  j["force_closure"] = o.force_closure.force_closure;
  j["timing_spread"] = o.timing_spread;
  j["penetration_depth"] = o.penetration_depth;
  if (!o.penetrating_body.empty()) j["penetrating_body"] = o.penetrating_body;
  ordered_json fingers = ordered_json::array();
  for (int f = 0; f < hand.num_fingers() && f < int(o.finger_s.size()); ++f)
    fingers.push_back({{"finger", hand.fingers()[f].name},
                       {"s", o.finger_s[f]},
                       {"stopped_by", grasp::to_string(o.finger_stop[f])}});
  j["fingers"] = fingers;
  j["motors"] = joints_json(o.motors);
  ordered_json contacts = ordered_json::array();
  for (const auto& c : o.contacts)
    contacts.push_back({{"body", c.body},
                        {"finger", c.finger < 0 ? "palm" : hand.fingers()[c.finger].name},
                        {"s", c.s},
                        {"point", vec_json(c.point)},
                        {"normal", vec_json(c.normal)},
                        {"gap", c.distance}});
  j["contacts"] = contacts;
  return j;
}

}  // namespace ugrasp::cli
