// Candidate hand poses (paper §4.1.1): "a roughly uniformly-distributed set of T_grasp ... obtained
// by aligning the hand approach direction with the main directions of the object and adding
// different orientations and offsets to the hand, similarly to Miller et al." (ICRA 2003), centred
// on the object's most likely pose.
//
// Main directions (object frame — for a sphere or a cylinder, candidate_frame() — the direction
// the palm moves in, toward the object):
//   box        the 6 face normals, inward (Miller's box grasps);
//   cylinder   the 2 axis directions and `radial_directions` radial ones (Miller's cap and side
//              grasps);
//   sphere     the 6 axis and 8 diagonal directions (14, roughly even on the sphere);
//   mesh       ± the 3 principal axes of the surface (area-weighted second moment of the
//              triangles about their area centroid).
// For each direction: `rolls` rotations about it (the closing axis turned in steps of 2π/rolls),
// every standoff (the gap between the palm plane and the object's extreme point along the
// approach) and every lateral offset along the closing axis. With the defaults the box gets
// 6 × 4 × 2 × 3 = 144 poses, the paper's count (Fig. 6). The hand's grasp centre is placed on the
// line through the object's centre along the approach, shifted by the lateral offset.
//
// Thread-safety: pure functions.
#pragma once

#include <string>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/robot/hand.hpp"
#include "ugrasp/shape/any_shape.hpp"

namespace ugrasp::grasp {

struct HandPoseOptions {
  /// Rolls about each approach direction, range [1, 72]. 4 (0, 90, 180, 270°): the hand is not
  /// symmetric (thumb on one side), so opposite rolls are different grasps.
  int rolls = 4;
  /// Palm-plane gaps from the object along the approach (m), each >= 0.
  std::vector<double> standoffs = {0.005, 0.02};
  /// Offsets of the grasp centre along the closing axis (m): where thumb and fingers meet.
  std::vector<double> lateral_offsets = {-0.01, 0.0, 0.01};
  /// Radial approach directions of a cylinder's side, range [1, 72].
  int radial_directions = 8;
};

/// One candidate: the palm pose in the world and how it was made.
struct HandPoseCandidate {
  Pose palm;
  Vec3 approach = Vec3::UnitZ();  ///< world frame, the palm's motion toward the object
  std::string direction;          ///< e.g. "+z face", "side 3", "principal -1"
  double roll = 0.0;              ///< rad
  double standoff = 0.0;          ///< m
  double lateral = 0.0;           ///< m
};

/// The main approach directions of a shape (object frame, unit, toward the object).
std::vector<std::pair<std::string, Vec3>> main_directions(const AnyShape& shape,
                                                          const HandPoseOptions& options = {});

/// max over the shape's points x of x·u (object frame, u unit): how far the shape reaches along u.
double support(const AnyShape& shape, const Vec3& u);

/// The palm pose (object frame) that puts the hand's approach along `approach` (object frame,
/// unit), its closing axis along `closing` (unit, ⟂ approach), the palm plane `standoff` away
/// from the object's extreme point and the grasp centre on the approach line through the
/// object's origin shifted by `lateral` along the closing axis.
Pose hand_pose_for(const AnyShape& shape, const robot::HandGraspSpec& hand, const Vec3& approach,
                   const Vec3& closing, double standoff, double lateral);

/// The frame the candidates are built in: `object_pose`, except for the rotations a shape cannot
/// show. A sphere's orientation and a cylinder's angle about its axis fit any cloud equally well,
/// so the most likely pose carries an arbitrary value of them, and candidates made in it would
/// point in arbitrary world directions (most out of the arm's reach). A sphere's frame is the
/// world's axes at its centre; a cylinder's keeps its axis (z) and takes as x the world axis least
/// aligned with it, made perpendicular. The shape, and so every simulation, is the same in either
/// frame.
Pose candidate_frame(const AnyShape& shape, const Pose& object_pose);

/// Every candidate of the header comment around `object_pose` (the most likely pose), built in
/// candidate_frame(shape, object_pose).
std::vector<HandPoseCandidate> sample_hand_poses(const AnyShape& shape, const Pose& object_pose,
                                                 const robot::HandGraspSpec& hand,
                                                 const HandPoseOptions& options = {});

}  // namespace ugrasp::grasp
