// Shared helpers for the estimate tests: an iCub-like viewpoint, object poses in front of it, and
// the four objects of data/objects/.
#pragma once

#include <string>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/io/shape_spec.hpp"
#include "ugrasp/shape/any_shape.hpp"

namespace ugrasp::estimate::testing {

/// The iCub v2 cyclopean eye position in the root frame at q = 0 (docs/design.md "iCub facts": eye
/// centres (-0.0564, ±0.034, 0.34685) m). Objects in front of the robot have x < 0.
inline const Vec3 kEye(-0.0564, 0.0, 0.34685);

/// A pose in front of and below the eyes, 0.3–0.4 m away (the iCub looking at a table), with a
/// uniformly random orientation.
inline Pose random_pose_in_front(Rng& rng) {
  const Vec3 dir = Vec3(-1.0, rng.uniform(-0.4, 0.4), rng.uniform(-1.2, -0.6)).normalized();
  return Pose(rng.rotation(), kEye + dir * rng.uniform(0.3, 0.4));
}

inline AnyShape load_object(const std::string& name) {
  return io::load_shape(std::string(UGRASP_DATA_DIR) + "/objects/" + name + ".yaml");
}

}  // namespace ugrasp::estimate::testing
