// Shared by `ugrasp fk` and `ugrasp ik`: where the bundled robot model is, loading it, and
// joint vectors typed on the command line (radians, or degrees with --degrees).
#pragma once

#include <cstdint>
#include <filesystem>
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

/// A whole number in [lo, hi] written with digits only (CLI11 would wrap "-1" to 2^64 - 1).
inline std::uint64_t parse_whole(const std::string& text, std::uint64_t lo, std::uint64_t hi,
                                 const std::string& option) {
  const std::string range = " (" + std::to_string(lo) + ".." + std::to_string(hi) + ")";
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
    throw InputError(option, "'" + text + "' is not a whole number" + range);
  std::uint64_t v = 0;
  for (char c : text) {
    const std::uint64_t digit = static_cast<std::uint64_t>(c - '0');
    if (v > (hi - digit) / 10) throw InputError(option, "'" + text + "' is out of range" + range);
    v = 10 * v + digit;
  }
  if (v < lo) throw InputError(option, "'" + text + "' is out of range" + range);
  return v;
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

}  // namespace ugrasp::cli
