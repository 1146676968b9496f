// The robot's collision geometry in the world: the hand (palm boxes and finger capsules) for a
// palm pose and a motor vector, and an arm chain's link capsules for a joint vector. Plain value
// types; FCL is not included here (src/grasp/ converts them).
//
// Allowed self-contacts (bodies that touch by construction and are never tested against each
// other): bodies of the same finger (adjacent phalanges share a joint) and the palm against
// every finger's first body (the proximal phalanx sits on the palm). Different fingers are
// tested against each other: a closing finger stops on another finger (paper §4.1.2).
//
// Thread-safety: pure functions.
#pragma once

#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/robot/chain.hpp"
#include "ugrasp/robot/hand.hpp"

namespace ugrasp::grasp {

/// Segment a-b swept by a sphere of `radius`, world frame.
struct WorldCapsule {
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();
  double radius = 0.0;
};

/// Box of full side lengths `size` at `pose`, world frame.
struct WorldBox {
  Pose pose;
  Vec3 size = Vec3::Zero();
};

struct Body {
  std::string name;
  /// Finger index in Hand::fingers(), -1 for the palm (or an arm link).
  int finger = -1;
  /// Position of this body within its finger (0 = proximal), or within its chain.
  int index = 0;
  std::variant<WorldCapsule, WorldBox> geometry;
};

/// World-frame shapes of `shapes` attached to the frames `frames` (already in the world).
void place_shapes(const std::vector<robot::CollisionShape>& shapes, const robot::FrameList& frames,
                  int finger, std::vector<Body>& out);

/// Palm and finger bodies with the palm frame at `palm` and the hand's motors at `motors`.
std::vector<Body> posed_hand(const robot::Hand& hand, const Pose& palm,
                             const robot::JointVector& motors);

/// Link bodies of an arm chain at joints q (world = the chain's root frame).
std::vector<Body> posed_chain(const robot::KinematicChain& chain, const robot::JointVector& q);

/// Whether two hand bodies may touch by construction (see the header comment).
bool allowed_self_contact(const Body& a, const Body& b);

/// Exact distance between two bodies (capsule-capsule, capsule-box and box-box; negative or
/// zero when they overlap), computed with FCL.
double body_distance(const Body& a, const Body& b);

/// Pairs (i, j), i < j, of hand bodies within `clearance` (touching counts) that may not touch.
std::vector<std::pair<int, int>> hand_self_collisions(const std::vector<Body>& bodies,
                                                      double clearance = 0.0);

}  // namespace ugrasp::grasp
