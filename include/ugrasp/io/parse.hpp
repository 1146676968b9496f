// Parsing of the small values typed on the command line: "X,Y,Z", "X,Y,Z,QW,QX,QY,QZ".
// Errors are InputError naming the option (e.g. "--pose") and the offending field.
#pragma once

#include <string>
#include <vector>

#include "ugrasp/core/pose.hpp"

namespace ugrasp::io {

/// Comma-separated finite numbers; `expected` < 0 accepts any count >= 1.
std::vector<double> parse_numbers(const std::string& text, int expected, const std::string& what);

/// "X,Y,Z" -> vector.
Vec3 parse_vec3(const std::string& text, const std::string& what);

/// "X,Y,Z,QW,QX,QY,QZ" -> pose. The quaternion is normalised; a zero quaternion is rejected.
Pose parse_pose(const std::string& text, const std::string& what);

/// Quaternion (w, x, y, z) from four numbers: normalised, zero rejected.
Quat make_unit_quaternion(double w, double x, double y, double z, const std::string& what);

}  // namespace ugrasp::io
