// Shared by `ugrasp fk` and `ugrasp ik`: where the bundled robot model is, loading it, and
// joint vectors typed on the command line (radians, or degrees with --degrees).
#pragma once

#include <filesystem>
#include <sstream>
#include <string>
#include <system_error>

#include "ugrasp/core/error.hpp"
#include "ugrasp/io/parse.hpp"
#include "ugrasp/robot/model.hpp"

namespace ugrasp::cli {

inline constexpr double kDegree = 3.14159265358979323846 / 180.0;

/// The bundled iCub model used when --robot is not given: first the installed copy
/// (<prefix>/share/ugrasp/robots/icub.yaml, next to <prefix>/bin/ugrasp), then the source tree
/// this program was built from (data/robots/icub.yaml).
inline std::string default_robot_path() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share/ugrasp/robots/icub.yaml";
    if (fs::exists(installed, ec)) return installed.string();
  }
  const fs::path source =
      fs::path(__FILE__).parent_path().parent_path().parent_path() / "data/robots/icub.yaml";
  if (fs::exists(source, ec)) return source.string();
  throw InputError("--robot",
                   "not given, and the bundled model was found neither at " +
                       (exe.parent_path().parent_path() / "share/ugrasp/robots").string() +
                       " nor at " + source.parent_path().string());
}

inline robot::RobotModel load_robot(const std::string& path) {
  return robot::load_robot_model(path.empty() ? default_robot_path() : path);
}

/// "q1,q2,..." with exactly chain.num_joints() values, converted to radians.
inline robot::JointVector parse_joints(const std::string& text, const robot::KinematicChain& chain,
                                       bool degrees, const std::string& option) {
  const int n = chain.num_joints();
  std::string names;
  for (const auto& j : chain.joints()) names += (names.empty() ? "" : ", ") + j.name;
  const auto values = io::parse_numbers(text, -1, option);
  if (static_cast<int>(values.size()) != n)
    throw InputError(option, "chain " + chain.name() + " takes " + std::to_string(n) +
                                 " joint values (" + names + "), got " +
                                 std::to_string(values.size()));
  robot::JointVector q(n);
  for (int j = 0; j < n; ++j) q[j] = values[j] * (degrees ? kDegree : 1.0);
  return q;
}

/// An angle for messages: "0.0959931 rad", or "5.5 deg" when the user typed degrees.
inline std::string format_angle(double rad, bool degrees) {
  std::ostringstream s;
  s << (degrees ? rad / kDegree : rad) << (degrees ? " deg" : " rad");
  return s.str();
}

/// "joint 7 (elbow) = 0 rad is outside [0.0959931 rad, 1.85005 rad]" when joint j of q is
/// outside its box (beyond a 1e-12 rad tolerance), or "" when it is inside.
inline std::string joint_outside_limits(const robot::KinematicChain& chain,
                                        const robot::JointVector& q, int j, bool degrees) {
  const auto& spec = chain.joints()[j];
  if (q[j] >= spec.min - 1e-12 && q[j] <= spec.max + 1e-12) return "";
  return "joint " + std::to_string(j + 1) + " (" + spec.name +
         ") = " + format_angle(q[j], degrees) + " is outside [" + format_angle(spec.min, degrees) +
         ", " + format_angle(spec.max, degrees) + "]";
}

}  // namespace ugrasp::cli
