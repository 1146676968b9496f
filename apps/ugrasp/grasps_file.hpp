// grasps.json (ugrasp.grasps/1, written by `ugrasp grasp`), as `ugrasp plan` reads it. In a file
// of its own so the grasps fuzzer (tests/fuzz/fuzz_grasps.cpp) can run the same code.
#pragma once

#include <string>
#include <vector>

#include "ugrasp/plan/reach_planner.hpp"

namespace ugrasp::cli {

/// The grasps in their order (best first). `path` names the source in errors; every error is an
/// InputError naming it and the field (`grasps[2].approach: not a unit vector`).
std::vector<plan::GraspTarget> parse_grasps_json(const std::string& text, const std::string& path);

/// Reads the file and parses it as above.
std::vector<plan::GraspTarget> read_grasps(const std::string& path);

}  // namespace ugrasp::cli
