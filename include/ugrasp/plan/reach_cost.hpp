// The reach cost of paper §4.2, Eq. (10), over the arm chain's configurations q:
//
//   c(q) = max( max_o 1/d(robot(q), o),  Σᵢ wᵢ / d(robot(q), object(Xᵢ)) )
//
// o ranges over the known obstacles (the table and the scene's boxes), (Xᵢ, wᵢ) over weighted
// object-pose hypotheses (representatives of the particle set, weights summing to 1), and every
// distance is clamped below at min_distance so that c stays finite (c ≤ 1/min_distance). robot(q)
// is the arm chain's link capsules at q (grasp::posed_chain) plus, when a hand is given, its palm
// box and finger capsules in the open posture with the palm at the chain's tip (posed_hand).
//
// Distances are exact: capsule vs a box, cylinder or sphere object and capsule vs an obstacle box
// in closed form (the segment's distance to the convex solid, minimised along the segment, minus
// the radius); the palm box vs anything, and any body vs a mesh object, with FCL's GJK
// (GST_INDEP), a mesh object being replaced by its convex hull (a solid; the distance to the hull
// is a lower bound of the distance to the mesh, equal for convex meshes). Broad phase: each
// body's bounding sphere against each hypothesis' bounding sphere gives a lower bound; a body is
// queried exactly only while its bound is below the best distance found so far for that
// hypothesis, which leaves the result exact.
//
// Thread-safety: a ReachCost is immutable after construction; every const member may be called
// from many threads at once (the call counter is atomic). Lifetime: it copies the chain, the
// hand, the shape and the hypotheses; nothing refers to the caller's objects.
#pragma once

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/grasp/grasp_simulation.hpp"
#include "ugrasp/grasp/hand_geometry.hpp"
#include "ugrasp/robot/chain.hpp"
#include "ugrasp/robot/hand.hpp"
#include "ugrasp/shape/any_shape.hpp"

namespace ugrasp::plan {

struct ReachCostOptions {
  /// Distances below this count as this (m), so that c(q) ≤ 1/min_distance. Range [1e-5, 0.1];
  /// default 1 mm (the bound keeps ∞ − ∞ out of the planner's cost differences; 1 mm is the
  /// simulation's contact distance).
  double min_distance = 1e-3;
  /// Self-collision is tested between bodies whose chain frames are at least this many frames
  /// apart (frame 0 = base, i+1 = after link i, the tip for the hand). Range >= 1; default 4:
  /// for the iCub arm (abdomen 2, chest 3, shoulder 4, upper arm 6, forearm 8, hand 11) that is
  /// torso and shoulder vs forearm and hand, and upper arm vs hand; the upper arm hangs against
  /// the chest by construction (gap 3) and the elbow joins upper arm and forearm (gap 2).
  int self_collision_frame_gap = 4;
};

/// The two terms of Eq. (10) at one configuration, and the distances behind them (m).
struct CostTerms {
  double cost = 0.0;           ///< max(obstacle_term, object_term)
  double obstacle_term = 0.0;  ///< max over obstacles of 1 / max(d, min_distance); 0 without any
  double object_term = 0.0;    ///< Σᵢ wᵢ / max(dᵢ, min_distance)
  /// Smallest robot-obstacle distance (≤ 0 in contact; +inf without obstacles).
  double obstacle_distance = 0.0;
  /// Robot-object distance at the first (heaviest) hypothesis and the smallest over all of them
  /// (≤ 0 in contact).
  double first_hypothesis_distance = 0.0;
  double nearest_hypothesis_distance = 0.0;
};

class ReachCost {
 public:
  /// `hand` may be null (the arm's capsules only); otherwise `open_motors` is its open posture.
  /// `hypotheses` and `weights` have the same, non-zero size; weights are finite, >= 0, with a
  /// positive sum (they are divided by it). Throws InputError("reach cost", ...) otherwise.
  ReachCost(const robot::KinematicChain& chain, const robot::Hand* hand,
            const robot::JointVector& open_motors, const AnyShape& object,
            std::vector<Pose> hypotheses, std::vector<double> weights,
            std::vector<grasp::EnvironmentBox> environment, ReachCostOptions options = {});
  ~ReachCost();
  ReachCost(ReachCost&&) noexcept;
  ReachCost& operator=(ReachCost&&) noexcept;

  /// c(q) of Eq. (10).
  double cost(const robot::JointVector& q) const;
  /// c(q) with its terms and distances.
  CostTerms terms(const robot::JointVector& q) const;

  /// The robot's bodies at q (arm capsules first, then the palm and the fingers).
  std::vector<grasp::Body> bodies(const robot::JointVector& q) const;
  /// Exact distance from the robot at q to the object at `pose` (≤ 0 in contact).
  double object_distance(const robot::JointVector& q, const Pose& pose) const;
  /// Exact distance from the robot at q to environment box `index` (≤ 0 in contact).
  double obstacle_distance(const robot::JointVector& q, std::size_t index) const;
  /// The state-validity margin at q: the smallest of the robot-obstacle distances and of the
  /// distances of the self-collision pairs (≤ 0 in contact). Obstacle contact is tested for
  /// every body; self-collision for the pairs of self_collision_pairs().
  double collision_clearance(const robot::JointVector& q) const;
  /// Pairs (i, j) of bodies() indices tested for self-collision: bodies attached to frames at
  /// least ReachCostOptions::self_collision_frame_gap frames apart along the chain (the hand's
  /// bodies are attached to the tip frame). Bodies closer along the chain share a joint or sit
  /// next to one and may touch by construction.
  const std::vector<std::pair<int, int>>& self_collision_pairs() const;

  const std::vector<Pose>& hypotheses() const;
  /// Normalised to sum 1.
  const std::vector<double>& weights() const;
  const std::vector<grasp::EnvironmentBox>& environment() const;
  const ReachCostOptions& options() const;
  const robot::KinematicChain& chain() const;
  /// cost() and terms() calls so far, over all threads.
  std::uint64_t calls() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ugrasp::plan
