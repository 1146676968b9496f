// grasps.json as `ugrasp plan` reads it (grasps_file.hpp).
#include "grasps_file.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ugrasp/core/error.hpp"
#include "ugrasp/io/output_file.hpp"
#include "ugrasp/io/parse.hpp"

namespace ugrasp::cli {

std::vector<plan::GraspTarget> parse_grasps_json(const std::string& text, const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e999
    throw InputError(path, std::string("not JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != "ugrasp.grasps/1")
    throw InputError(path, "format: expected \"ugrasp.grasps/1\"");
  if (!j.contains("grasps") || !j["grasps"].is_array())
    throw InputError(path, "grasps: missing or not an array");
  if (j["grasps"].empty()) throw InputError(path, "grasps: empty (no grasp to reach)");
  const auto numbers = [&](const nlohmann::json& v, std::size_t n, const std::string& field) {
    if (!v.is_array() || (n > 0 && v.size() != n) || v.empty())
      throw InputError(path, field + ": expected " + (n ? std::to_string(n) : "some") + " numbers");
    std::vector<double> out;
    for (const auto& x : v) {
      if (!x.is_number() || !std::isfinite(x.get<double>()))
        throw InputError(path, field + ": not a finite number");
      out.push_back(x.get<double>());
    }
    return out;
  };
  std::vector<plan::GraspTarget> out;
  for (std::size_t i = 0; i < j["grasps"].size(); ++i) {
    const auto& g = j["grasps"][i];
    const std::string at = "grasps[" + std::to_string(i) + "]";
    if (!g.is_object() || !g.contains("hand_pose") || !g.contains("approach") ||
        !g.contains("arm_joints"))
      throw InputError(path, at + ": needs hand_pose, approach and arm_joints");
    const auto& hp = g["hand_pose"];
    if (!hp.is_object() || !hp.contains("position") || !hp.contains("orientation"))
      throw InputError(path, at + ".hand_pose: needs position and orientation");
    const auto p = numbers(hp["position"], 3, at + ".hand_pose.position");
    const auto q = numbers(hp["orientation"], 4, at + ".hand_pose.orientation");
    const auto a = numbers(g["approach"], 3, at + ".approach");
    const auto joints = numbers(g["arm_joints"], 0, at + ".arm_joints");
    plan::GraspTarget t;
    t.palm = Pose(io::make_unit_quaternion(q[0], q[1], q[2], q[3],
                                           path + ": " + at + ".hand_pose.orientation"),
                  Vec3(p[0], p[1], p[2]));
    t.approach = Vec3(a[0], a[1], a[2]);
    if (!(std::abs(t.approach.norm() - 1.0) < 1e-6))
      throw InputError(path, at + ".approach: not a unit vector");
    if (joints.size() > std::size_t(robot::kMaxJoints))
      throw InputError(path, at + ".arm_joints: too many values");
    t.arm_joints.resize(Eigen::Index(joints.size()));
    for (std::size_t k = 0; k < joints.size(); ++k) t.arm_joints[Eigen::Index(k)] = joints[k];
    out.push_back(std::move(t));
  }
  return out;
}

std::vector<plan::GraspTarget> read_grasps(const std::string& path) {
  return parse_grasps_json(io::read_text_file(path), path);
}

}  // namespace ugrasp::cli
