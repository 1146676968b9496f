// Closed-loop inverse kinematics (the paper's [8]): damped least squares on the tip pose error,
// position and orientation together, with joint limits and linear joint constraints enforced at
// every step, and random restarts that collect several distinct solutions for one pose.
//
// One start (Levenberg-Marquardt form of damped least squares, Sugihara 2011 damping):
//   e   = [p* - p ; L·log(R*·Rᵀ)]                 (root frame; L = rotation_scale, m/rad)
//   μ   = ½|e|² + damping                          (damping shrinks as the error shrinks)
//   Δq  = (J P)ᵀ ((J P)(J P)ᵀ + μ I)⁻¹ e           (P projects out the active constraints)
//   q'  = project(q + Δq)                          (joint box clamp, then the linear rows)
//   accept q' if |e| decreased (damping /= 2), else damping *= 4.
// Active constraints are the joint bounds and linear rows the point sits on whose unconstrained
// step would push outward; they are removed from the step by the null-space projector P, so the
// free joints compensate instead of the step being clipped away.
//
// Restarts: the first start is `IkOptions::initial` (or the middle of the joint box), the next
// ones are drawn uniformly inside the limits and constraints from Rng(seed).stream(attempt), so
// results depend only on (chain, target, options). A solution closer than `distinct_distance`
// (joint-space L2) to one already found is dropped.
//
// Unreachable: a target farther from the chain's base than its max_reach() is rejected before
// any iteration; otherwise the work is bounded by max_attempts × max_iterations steps.
//
// Thread-safety: IkSolver is immutable; solve() is const and may run on many threads at once.
// Lifetime: the solver keeps a reference to the chain, which must outlive it.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/robot/chain.hpp"

namespace ugrasp::robot {

struct IkOptions {
  /// Distinct solutions wanted, 1..max_attempts. The paper keeps several IK solutions of one hand
  /// pose and uses the collision-free ones (§4, Figs. 14 and 17).
  int solutions = 1;
  /// Starts tried at most (1..1000). On 5000 reachable near-limit iCub arm poses every solve
  /// needed <= 26 starts (99.8 % <= 16); 48 leaves a margin and bounds an unreachable query to
  /// a few ms (docs/robot.md).
  int max_attempts = 48;
  /// Damped least-squares steps per start (10..1000). Converging starts take 5-40.
  int max_iterations = 100;
  /// Convergence: position error (m) and orientation error (rad); defaults 10 µm and 0.006°,
  /// well inside the 1 mm / 1° the grasp stage needs.
  double position_tolerance = 1e-5;
  double orientation_tolerance = 1e-4;
  /// Weight of orientation against position in the error (m per rad). 0.1 m ≈ a hand length, so
  /// 1° of palm rotation counts like 1.7 mm of palm travel.
  double rotation_scale = 0.1;
  /// Floor of the damping (m²), range 1e-8..1e-1. Sugihara's (2011) bias term.
  double damping = 1e-4;
  /// Two solutions closer than this in joint space (L2, rad) are the same solution.
  double distinct_distance = 0.2;
  /// A start whose error |e| has not halved in this many steps (accepted or rejected) is
  /// abandoned, range 5..max_iterations. 10 loses no solvable pose on 5000 near-limit test
  /// poses against 25, and cuts the cost of an unreachable target 2.4x (docs/robot.md).
  int stall_window = 10;
  std::uint64_t seed = 1;
  /// First start (clamped into the limits); the middle of the joint box when empty.
  std::optional<JointVector> initial;
};

enum class IkStatus {
  kSolved,        // at least one solution
  kBeyondReach,   // the target is farther than the chain can reach: no iteration was run
  kNotConverged,  // every start failed
};

struct IkSolution {
  JointVector joints;
  double position_error = 0.0;     // m
  double orientation_error = 0.0;  // rad, geodesic angle between target and achieved
};

struct IkResult {
  IkStatus status = IkStatus::kNotConverged;
  std::vector<IkSolution> solutions;  // in the order found
  int attempts = 0;                   // starts used
  int iterations = 0;                 // DLS steps over all starts
  bool solved() const { return status == IkStatus::kSolved; }
};

class IkSolver {
 public:
  explicit IkSolver(const KinematicChain& chain, IkOptions options = {});

  const IkOptions& options() const { return options_; }
  const KinematicChain& chain() const { return chain_; }

  IkResult solve(const Pose& target) const;
  /// Same, with options overridden for this call (e.g. another seed or start).
  IkResult solve(const Pose& target, const IkOptions& options) const;

  /// A start drawn uniformly inside the joint box and the linear constraints (rejection sampling,
  /// then projection if 200 draws all fail). Deterministic in `rng`.
  JointVector random_feasible(Rng& rng) const;

 private:
  const KinematicChain& chain_;
  IkOptions options_;
};

/// Convenience: IkSolver(chain, options).solve(target).
IkResult solve_ik(const KinematicChain& chain, const Pose& target, const IkOptions& options = {});

}  // namespace ugrasp::robot
