// The reaching motion of paper §4.2: a path of the arm chain from the start joints to a chosen
// grasp that stays away from where the object might be (Eq. 10, plan/reach_cost.hpp) and from
// the known obstacles, planned with a bidirectional T-RRT (BiT-RRT, Devaurs, Siméon, Cortés,
// ICRA 2013; T-RRT: Jaillet, Cortés, Siméon, T-RO 2010) built on OMPL.
//
//   configuration space  RealVectorStateSpace(n), bounds = the chain's joint box; the chain's
//                        linear constraints (chain.is_feasible) are checked with validity
//   state validity       arm capsules and open hand vs the table and obstacles, and the
//                        self-collision pairs of ReachCost, at a distance > clearance
//   motion validity      discrete checks every validity_resolution × the space's extent (own
//                        motion validator; OMPL's resolution is left at its default)
//   objective            OMPL's MechanicalWorkOptimizationObjective with stateCost = c(q);
//                        motion cost max(0, c(b) − c(a)) + 1e-5·|b − a|
//   transition test      each tree tests a new edge from its node to the new state (its growth
//                        direction): the tree rooted at the pre-grasp, which sits next to the
//                        object and often the table (high cost), descends from it freely and
//                        climbs reluctantly, like the start tree. OMPL 1.5.2's BiTRRT tests the
//                        goal tree along the final path instead, so every step away from the goal
//                        is a climb of the whole cost difference and every step further up is
//                        free: its goal tree explores the most expensive places (c = 1000, the
//                        hand 1 mm from the table), and each accepted descent divides T by up to
//                        e^9; with nFail_max = 150 it found no path in 5 s (docs/plan.md). Paper
//                        §4.2 uses the second tree because the goal costs so much.
//   temperature          the paper's nFail_max = 150 (T-RRT's failures before T doubles) has no
//                        counterpart in OMPL 1.5.2, whose BiTRRT multiplies T by
//                        exp(temp_change_factor) after every failed transition test: one
//                        doubling per nFail_max failures is temp_change_factor = ln 2 / nFail_max
//   goal                 the pre-grasp: the grasp's palm pose moved back along −approach by
//                        pregrasp_distance, solved by IK from the grasp's arm joints (several
//                        solutions: OMPL GoalStates); a solution counts when it is valid and the
//                        straight joint-space segment from it to the grasp's arm joints is valid
//                        (densely checked; not costed: the hand ends on the object) and keeps the
//                        palm within approach_max_deviation of the approach line
//   post-processing      cost-aware shortcutting: a shortcut between two waypoints replaces the
//                        part between them only when it is valid and neither its largest cost,
//                        its mechanical work nor its length-weighted mean cost, all evaluated
//                        every cost_step along it, exceeds the replaced part's (OMPL's
//                        PathSimplifier judges a shortcut by its end points only, so it would cut
//                        through the cost map)
//
// Fallback: the grasps are tried in order (best first). A grasp without a valid goal is skipped
// at no search time; one with goals gets a share of the time limit, the time left divided by the
// number of grasps still allowed (max_grasps minus those searched so far), so the best grasp gets
// time_limit / max_grasps and time a search leaves unused passes on to the next. The first grasp
// with a path is reached; the path is start → pre-grasp (planned) → grasp (the approach).
// RRTConnect (Kuffner & LaValle, ICRA 2000) is the cost-blind baseline, with the same goals and
// post-processing.
//
// Determinism: the samplers are seeded from `seed` (each sampler OMPL allocates gets seed + k),
// so the same inputs and seed give the same path, within the time shares; the tree search is
// single threaded, and `threads` only spreads order-independent work (the goals' IK for a batch
// of grasps, the waypoints' distances), so the result does not depend on it. OMPL's global RNG
// seed (ompl::RNG::setSeed) is set to the first call's seed once per
// process; it only drives the nearest-neighbour structure's internal choices, not which neighbour
// is returned. OMPL's console output is limited to warnings and errors (on stderr) by the first
// call. Thread-safety: plan_reach may run concurrently on different inputs once the first call
// has returned. Lifetime: nothing is kept after it returns.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "ugrasp/core/error.hpp"
#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/estimate/representatives.hpp"
#include "ugrasp/grasp/grasp_simulation.hpp"
#include "ugrasp/plan/reach_cost.hpp"
#include "ugrasp/robot/model.hpp"

namespace ugrasp::plan {

/// kBiTrrt: the bidirectional T-RRT with each tree's transition test in its growth direction
/// (the header comment says why); kOmplBiTrrt: OMPL 1.5.2's BiTRRT as it is, kept for
/// comparison; kRrtConnect: the cost-blind baseline.
enum class PlannerKind { kBiTrrt, kOmplBiTrrt, kRrtConnect };
/// "bitrrt", "ompl-bitrrt", "rrtconnect".
const char* to_string(PlannerKind kind);

/// OMPL BiTRRT's parameters (ompl::geometric::BiTRRT, OMPL 1.5.2 defaults unless stated).
struct BiTrrtParams {
  /// nFail_max, mapped to temp_change_factor = ln 2 / nfail_max (see the header comment).
  /// Range >= 1; default 150, the paper's (§4.2). (OMPL's own BiTRRT, kOmplBiTrrt, finds no path
  /// within 5 s with it on the bundled scenes: its goal tree cannot leave the goal downhill.)
  int nfail_max = 150;
  /// Initial temperature T₀ in cost units (m⁻¹): an uphill step of Δc passes while Δc < T ln 2.
  /// Range > 0; default 1: start cold, as T-RRT does (Jaillet et al. 2010), so the first climbs
  /// that pass are < 0.7 m⁻¹, a few % of a hand 5 cm from the table (20 m⁻¹); the temperature
  /// rises only when the trees are stuck. OMPL's default of 100 accepts any climb < 69 m⁻¹
  /// (from the start to the hand within 12 mm of the table) until it has cooled.
  double init_temperature = 1.0;
  /// Exploration vs refinement: a node farther than this from its nearest neighbour is a
  /// frontier node (joint-space L2, rad); 0 = OMPL's automatic 0.01 × the space's extent.
  double frontier_threshold = 0.0;
  /// Largest refinement-to-frontier node ratio. Range (0, 1]; default 0.1 (OMPL).
  double frontier_node_ratio = 0.1;
  /// Motions whose cost exceeds this are rejected outright. Range > 0; default +inf (OMPL).
  double cost_threshold = std::numeric_limits<double>::infinity();
};

struct ReachPlannerOptions {
  PlannerKind planner = PlannerKind::kBiTrrt;
  BiTrrtParams bitrrt;
  /// Planning time limit (s) over all the grasps searched, for the tree searches only (not the
  /// goals' IK nor the post-processing). Range (0, 3600]; default 5 s.
  double time_limit = 5.0;
  /// Grasps searched at most (those with a valid goal; grasps without one are skipped and do not
  /// count). Each gets the time left divided by the searches still allowed, so the best grasp
  /// gets time_limit / max_grasps. Range [1, 1000]; default 4: 1.25 s for the best grasp at the
  /// default time limit, 35-100 x the median BiTRRT planning time measured on the bundled scenes
  /// (docs/plan.md).
  int max_grasps = 4;
  /// Threads for the goals' IK (a batch of this many grasps at a time) and the waypoints'
  /// distances; 0 = all cores. The tree search is single threaded. The result does not depend
  /// on it. Range [0, 1024]; default 0.
  unsigned threads = 0;
  /// Seed of the samplers and the shortcutting. Any value; default 1.
  std::uint32_t seed = 1;
  /// Largest tree-extension step (joint-space L2, rad); 0 = OMPL's automatic 0.2 × 0.175 × the
  /// space's extent for BiTRRT, 0.2 × extent for RRTConnect.
  double range = 0.0;
  /// Motions are checked every this fraction of the joint space's extent, by our own motion
  /// validator (OMPL's setStateValidityCheckingResolution stays at its default: BiTRRT only
  /// connects its trees within 10 x OMPL's longest valid segment). Range (0, 0.1]; default
  /// 0.002: the iCub arm's extent is 5.9 rad, so a check every 0.012 rad, at most ~8 mm of
  /// travel of a point 0.65 m from the torso axis between checks.
  double validity_resolution = 0.002;
  /// States are valid when every checked distance exceeds this (m). Range [0, 0.1]; default 0.
  double clearance = 0.0;
  /// The object at its most likely pose (the heaviest representative) is an obstacle for the
  /// planned part (start → pre-grasp), not for the approach. Eq. (10) only makes the object
  /// expensive: without this a cost-blind planner (or a hot BiTRRT) moves through it.
  bool avoid_most_likely = true;
  /// Pre-grasp distance back along −approach (m). Range [0, 0.3]; default 5 cm (a hand's width,
  /// enough for the open fingers to clear the object's surface).
  double pregrasp_distance = 0.05;
  /// IK solutions of the pre-grasp pose tried as goals (the first starts from the grasp's arm
  /// joints). Range [1, 20]; default 4.
  int pregrasp_solutions = 4;
  /// Largest distance of the palm from the straight approach line along the joint-space
  /// segment pre-grasp → grasp (m). Range > 0; default 5 mm.
  double approach_max_deviation = 0.005;
  /// Shortcut attempts of the post-processing; 0 keeps the planner's path. Range [0, 100000];
  /// default 200.
  int shortcut_attempts = 200;
  /// Cost (and per-waypoint output) sampling step along path segments (joint-space L2, rad).
  /// Range (0, 1]; default 0.05 rad.
  double cost_step = 0.05;
  /// Object-pose hypotheses of Eq. (10): K representatives of the particle set
  /// (estimate/representatives.hpp). Default K = 30: the cost's relative error from the
  /// reduction is then of order 1/√30 ≈ 18 % where one hypothesis dominates, and a cost call
  /// stays in the tens of µs (docs/plan.md).
  estimate::RepresentativeOptions representatives = [] {
    estimate::RepresentativeOptions o;
    o.count = 30;
    return o;
  }();
  ReachCostOptions cost;
};

/// A grasp to reach (a grasps.json entry).
struct GraspTarget {
  Pose palm;                     ///< palm pose (the chain's tip), world frame
  Vec3 approach = Vec3::Zero();  ///< unit, world frame: the palm moves along it to the object
  robot::JointVector arm_joints;
};

struct ReachProblem {
  const robot::RobotModel* robot = nullptr;
  std::string arm_chain;  ///< e.g. "right_arm"
  std::string hand;       ///< e.g. "right_hand"; its grasp block's open posture is used
  AnyShape object;
  std::vector<estimate::Particle> particles;  ///< the pose distribution, heaviest first
  std::vector<grasp::EnvironmentBox> environment;
  std::vector<double> start_joints;
  std::vector<GraspTarget> grasps;  ///< best first
  /// Where start_joints and grasps came from, for error messages (e.g. the scene file and
  /// grasps.json).
  std::string start_source = "start_joints", grasps_source = "grasps";
};

struct Waypoint {
  robot::JointVector q;
  double cost = 0.0;                  ///< c(q), Eq. (10)
  double obstacle_clearance = 0.0;    ///< to the table and obstacles (m)
  double object_clearance = 0.0;      ///< to the object at the most likely (first) hypothesis (m)
  double hypotheses_clearance = 0.0;  ///< to the nearest hypothesis (m)
  bool approach = false;              ///< on the final approach segment (after the pre-grasp)
};

struct PathStats {
  /// Over the planned part (start → pre-grasp), sampled every cost_step.
  double max_cost = 0.0;
  double mean_cost = 0.0;  ///< length-weighted (trapezoid rule)
  double work = 0.0;       ///< mechanical work Σ max(0, c(k+1) − c(k))
  double length = 0.0;     ///< joint-space L2 length (rad)
  double min_obstacle_clearance = 0.0;
  double min_object_clearance = 0.0;      ///< most likely pose
  double min_hypotheses_clearance = 0.0;  ///< any hypothesis
};

/// What the bidirectional T-RRT (kBiTrrt) did during the search; `valid` is false for the other
/// planners.
struct TreeStats {
  bool valid = false;
  std::uint64_t iterations = 0, start_nodes = 0, goal_nodes = 0;
  std::uint64_t transition_tests = 0, transition_failures = 0, uphill_accepted = 0;
  double final_temperature = 0.0, min_temperature = 0.0, max_temperature = 0.0;
};

/// One grasp considered, in the order they were tried.
struct GraspAttempt {
  int index = 0;                  ///< into ReachProblem::grasps
  int goal_states = 0;            ///< valid pre-grasp configurations (0: not searched)
  double time_share = 0.0;        ///< search time allowed (s); 0 when not searched
  double planning_seconds = 0.0;  ///< search time used (s)
  bool reached = false;
  std::string outcome;  ///< "reached", or why not
};

struct ReachPath {
  /// Start, planned part, pre-grasp, approach, grasp arm joints (last), at most cost_step apart.
  std::vector<Waypoint> waypoints;
  int pregrasp_waypoint = 0;  ///< index of the pre-grasp in waypoints
  int grasp_index = 0;        ///< into ReachProblem::grasps: the grasp reached
  int goal_states = 0;        ///< valid pre-grasp configurations given to the planner
  /// Every grasp tried, the reached one last.
  std::vector<GraspAttempt> attempts;
  /// "grasps[i]: why" for each grasp tried before the reached one (no valid pre-grasp or
  /// approach, or no path within its time share).
  std::vector<std::string> skipped;
  PathStats stats;
  double approach_length = 0.0;  ///< rad
  /// Planner output before post-processing (states, stats).
  int raw_states = 0;
  PathStats raw_stats;
  int shortcuts_tried = 0, shortcuts_accepted = 0;
  TreeStats tree;
  std::uint64_t cost_calls = 0;      ///< c(q) evaluations (after the cache)
  double cost_seconds = 0.0;         ///< time spent in them
  double planning_seconds = 0.0;     ///< the tree searches, over all grasps tried
  double postprocess_seconds = 0.0;  ///< shortcutting and resampling
  double total_seconds = 0.0;
  int representatives = 0;  ///< hypotheses in the cost
  double extent = 0.0;      ///< the joint space's maximum extent (rad)
};

/// What plan_reach throws when no grasp is reached: a NoSolution (exit 3) that also carries the
/// grasps tried (`tried().attempts` and `skipped`; no waypoints). time_limit_reached() is true
/// when at least one grasp was searched: a search ends without a path only when its time share
/// runs out, so more time might have reached it; false when no grasp had a valid goal.
class ReachNotFound : public NoSolution {
 public:
  ReachNotFound(const std::string& what, ReachPath tried, bool time_limit_reached)
      : NoSolution(what), tried_(std::move(tried)), time_limit_reached_(time_limit_reached) {}
  const ReachPath& tried() const { return tried_; }
  bool time_limit_reached() const { return time_limit_reached_; }

 private:
  ReachPath tried_;
  bool time_limit_reached_;
};

/// Plans the reach. Throws InputError(start_source, "start_joints: ...") for start joints of the
/// wrong count, outside the limits or constraints, or in collision; InputError(grasps_source,
/// "grasps...") for no grasps or arm joints of the wrong count; InputError for a robot without
/// the chain or hand and for options out of range; ReachNotFound, naming every grasp tried and
/// why it failed, when none of them is reached (no valid goal, or no path within its time share).
ReachPath plan_reach(const ReachProblem& problem, const ReachPlannerOptions& options = {});

}  // namespace ugrasp::plan
