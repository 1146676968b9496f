// Parsing of the small values typed on the command line: "0.005", "20", "X,Y,Z",
// "X,Y,Z,QW,QX,QY,QZ". Every command uses these (one parser per kind of value), so the same
// input is accepted or rejected with the same words everywhere. Errors are InputError naming the
// option (e.g. "--pose") and the offending field.
//
// Thread-safety: reentrant (no shared state).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ugrasp/core/pose.hpp"

namespace ugrasp::io {

/// Comma-separated finite numbers; `expected` < 0 accepts any count >= 1. A value too large for
/// a double is "out of range"; one too small (underflow) reads as the nearest double.
std::vector<double> parse_numbers(const std::string& text, int expected, const std::string& what);

/// One finite number, e.g. the value of "--sigma".
double parse_number(const std::string& text, const std::string& what);

/// A whole number in [lo, hi], decimal digits only: "-1", "+3", "1e3", " 7" and "" are rejected
/// (CLI11's own conversion would wrap "-1" to 2^64 - 1).
std::uint64_t parse_count(const std::string& text, std::uint64_t lo, std::uint64_t hi,
                          const std::string& what);

/// "X,Y,Z" -> vector.
Vec3 parse_vec3(const std::string& text, const std::string& what);

/// "X,Y,Z,QW,QX,QY,QZ" -> pose. The quaternion is normalised; a zero quaternion is rejected.
Pose parse_pose(const std::string& text, const std::string& what);

/// Quaternion (w, x, y, z) from four numbers: normalised, zero rejected.
Quat make_unit_quaternion(double w, double x, double y, double z, const std::string& what);

}  // namespace ugrasp::io
