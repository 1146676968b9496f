// Helpers shared by the grasp tests: the bundled iCub, the paper's objects, hand poses.
#pragma once

#include <string>

#include "ugrasp/grasp/grasp_simulation.hpp"
#include "ugrasp/grasp/hand_poses.hpp"
#include "ugrasp/robot/model.hpp"

namespace ugrasp::grasp::test {

inline const robot::RobotModel& icub() {
  static const robot::RobotModel model =
      robot::load_robot_model(std::string(UGRASP_DATA_DIR) + "/robots/icub.yaml");
  return model;
}
inline const robot::Hand& right_hand() { return icub().hand("right_hand"); }

/// The bundled box object's size (data/objects/box.yaml).
inline Box paper_box() { return Box(Vec3(0.055, 0.035, 0.085)); }

/// A hand pose at an object at the identity, approach and closing in the object frame.
inline Pose hand_pose(const AnyShape& shape, const Vec3& approach, const Vec3& closing,
                      double standoff, double lateral) {
  return hand_pose_for(shape, *right_hand().grasp(), approach.normalized(), closing.normalized(),
                       standoff, lateral);
}

}  // namespace ugrasp::grasp::test
