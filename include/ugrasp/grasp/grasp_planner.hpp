// The grasp stage in one call (paper §4.1, Fig. 5): sample hand poses about the most likely
// object pose (§4.1.1), discard the unreachable ones (the arm chain's IK within its limits) and
// those where the open hand or the arm collides with the table or an obstacle, then rank the
// others by the robust score of Eq. (7):
//
//   score(T) = Σᵢ wᵢ p(S | T, Xᵢ),   p(S | T, Xᵢ) ∈ {0, 1} (Eq. 8, grasp_simulation.hpp)
//
// over K representatives (Xᵢ, wᵢ) of the particle set (estimate/representatives.hpp: stratified
// along a space-filling curve; the score's error from the reduction has standard deviation at
// most 0.5/√K). Mode kBestParticle scores every pose at the best particle alone (what a
// single-estimate method does), for comparison.
//
// Determinism: the result depends only on the inputs and the options, not on the thread count
// (each (pose, representative) simulation writes its own slot; sums run in a fixed order).
// Thread-safety: plan_grasps may run concurrently on different inputs. Lifetime: nothing is kept.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "ugrasp/estimate/representatives.hpp"
#include "ugrasp/grasp/grasp_simulation.hpp"
#include "ugrasp/grasp/hand_poses.hpp"
#include "ugrasp/robot/ik.hpp"
#include "ugrasp/robot/model.hpp"

namespace ugrasp::grasp {

enum class ScoreMode { kRobust, kBestParticle };
/// "robust", "best-particle".
const char* to_string(ScoreMode mode);

struct GraspPlannerOptions {
  HandPoseOptions poses;
  SimulationOptions simulation;
  estimate::RepresentativeOptions representatives;
  /// IK per hand pose: one solution, and when its arm collides up to `solutions` distinct arm
  /// configurations in turn; the first collision-free one is kept (the paper keeps several IK
  /// solutions, Figs. 14, 17). max_attempts 24 instead of the solver's 48: most candidates are
  /// unreachable (from below, behind, or with the wrist beyond its limits) and each costs every
  /// start; on 5000 reachable near-limit iCub poses no solve needed more than 26 starts and
  /// 99.8 % at most 16 (docs/robot.md).
  robot::IkOptions ik = [] {
    robot::IkOptions o;
    o.solutions = 3;
    o.max_attempts = 24;
    return o;
  }();
  /// Arm and open hand must stay at least this far from the table and obstacles (m), >= 0.
  double clearance = 0.0;
  ScoreMode mode = ScoreMode::kRobust;
  /// Worker threads, 0 = all cores.
  unsigned threads = 0;
  /// Wall-clock budget (s); 0 = none. With a budget the candidates are examined (IK, collision,
  /// Eq. 7) in blocks of kTimeLimitBlock in sampling order, and the budget is checked between
  /// blocks: once spent, the plan holds the grasps of the blocks done (the first block always
  /// runs), counts.not_examined the rest, and time_limit_reached is set. The grasps of a block
  /// do not depend on the blocking, so a budget that does not bind changes nothing. Range >= 0.
  double time_limit = 0.0;
};

/// Candidates per block when GraspPlannerOptions::time_limit is set.
inline constexpr std::size_t kTimeLimitBlock = 32;

struct GraspCounts {
  int sampled = 0;
  int unreachable = 0;
  int colliding = 0;
  int scored = 0;
  /// Sampled but not examined: the time limit ran out first.
  int not_examined = 0;
};

struct Grasp {
  HandPoseCandidate pose;
  robot::JointVector arm_joints;
  /// Eq. (7) over the representatives (or 0/1 at the best particle).
  double score = 0.0;
  /// Representatives at which the simulated grasp succeeds.
  int successes = 0;
  /// The simulation at the most likely pose: its outcome, contacts, ε and motors at contact.
  GraspOutcome at_best;
};

struct GraspPlan {
  GraspCounts counts;
  /// Sorted by score, then by ε at the most likely pose, then by sampling order.
  std::vector<Grasp> grasps;
  estimate::RepresentativeSet representatives;
  Pose most_likely;
  /// GraspPlannerOptions::time_limit ran out before every candidate was examined.
  bool time_limit_reached = false;
  double seconds = 0.0;
};

/// The inputs of the grasp stage.
struct GraspProblem {
  const robot::RobotModel* robot = nullptr;
  std::string arm_chain;  ///< e.g. "right_arm"
  std::string hand;       ///< e.g. "right_hand"
  AnyShape object;
  std::vector<estimate::Particle> particles;  ///< the pose distribution (weights sum to 1)
  Pose most_likely;                           ///< the best particle
  std::vector<EnvironmentBox> environment;    ///< table and obstacles
  std::vector<double> start_joints;           ///< IK's first start (may be empty)
};

/// Throws InputError when the robot lacks the chain or the hand, or the hand has no grasp block.
GraspPlan plan_grasps(const GraspProblem& problem, const GraspPlannerOptions& options = {});

}  // namespace ugrasp::grasp
