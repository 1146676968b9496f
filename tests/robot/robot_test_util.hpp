// Helpers shared by the robot tests: the bundled iCub model, degree conversion.
#pragma once

#include <string>

#include "ugrasp/robot/model.hpp"

namespace ugrasp::robot::test {

inline constexpr double kDeg = 3.14159265358979323846 / 180.0;

inline std::string icub_path() { return std::string(UGRASP_DATA_DIR) + "/robots/icub.yaml"; }

/// Loaded once per test binary (immutable, shared).
inline const RobotModel& icub() {
  static const RobotModel model = load_robot_model(icub_path());
  return model;
}

inline JointVector degrees(std::initializer_list<double> values) {
  JointVector q(static_cast<Eigen::Index>(values.size()));
  int i = 0;
  for (double v : values) q[i++] = v * kDeg;
  return q;
}

}  // namespace ugrasp::robot::test
