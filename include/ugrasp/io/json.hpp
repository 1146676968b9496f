// JSON conversions shared by the command line and the result writers. Includes nlohmann/json:
// include it only from .cpp files, never from widely included headers.
#pragma once

#include <nlohmann/json.hpp>

#include "ugrasp/core/pose.hpp"

namespace ugrasp::io {

/// {"position": [x, y, z], "orientation": [w, x, y, z]} (docs/design.md "Units and frames").
nlohmann::json pose_to_json(const Pose& p);
/// Inverse of pose_to_json; InputError names `where` and the missing or malformed field.
Pose pose_from_json(const nlohmann::json& j, const std::string& where);

nlohmann::json vec_to_json(const Vec3& v);
nlohmann::json matrix_to_json(const Eigen::MatrixXd& m);  // rows of numbers

}  // namespace ugrasp::io
