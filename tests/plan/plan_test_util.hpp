// Fixtures shared by the plan tests: the bundled iCub's right arm and the scenes' start joints.
#pragma once

#include <vector>

#include "grasp/grasp_test_util.hpp"

namespace ugrasp::plan::test {

inline const robot::KinematicChain& arm() { return grasp::test::icub().chain("right_arm"); }

// data/scenes/box_front's start joints (torso 3, arm 7). At the start the palm is at
// (-0.30, 0.20, 0.025), fingers forward (-x), palm facing -y.
inline const std::vector<double> kStart{0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0};

}  // namespace ugrasp::plan::test
