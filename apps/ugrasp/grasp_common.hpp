// Shared by `ugrasp grasp` and `ugrasp grasp-check`: the scene's robot, hand and environment, and
// the JSON of a simulated grasp. Included only by the grasp commands (nlohmann/json inside).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "robot_options.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/grasp/grasp_simulation.hpp"
#include "ugrasp/io/json.hpp"
#include "ugrasp/io/scene_file.hpp"
#include "ugrasp/robot/model.hpp"

namespace ugrasp::cli {

using ordered_json = nlohmann::ordered_json;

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
