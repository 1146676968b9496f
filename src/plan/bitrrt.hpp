// A bidirectional T-RRT (Devaurs, Siméon, Cortés, ICRA 2013; the tests of T-RRT, Jaillet, Cortés,
// Siméon, T-RO 26(4) 2010) whose two trees each test a new edge in the direction they grow: from
// the tree's node toward the new state. OMPL 1.5.2's BiTRRT tests the goal tree's edges in the
// direction of the final path instead (motionCost(new, nearest)), which makes every step away
// from a high-cost goal an uphill move of the full cost difference and every step further up a
// free one. Paper §4.2 uses the bidirectional version precisely because the goal (the hand next to
// the object) has a very high cost: the goal tree must be able to leave it downhill.
//
// Otherwise the same structure as OMPL 1.5.2's BiTRRT: one shared temperature and frontier
// counters; the transition test accepts a motion of cost Δc (the objective's motionCost from the
// tree's node to the new state) when Δc < 1e-4 or exp(−Δc/T) > 0.5; an accepted climb divides T
// by exp(Δc / (0.1 (c_worst − c_best))) over the stored nodes' state costs, a failed test
// multiplies it by exp(temp_change_factor); minimum expansion control on the step length; after
// each added node the other tree extends greedily toward it while it advances, when it is within
// connection_range. Goals: every state of the goal (a GoalStates) is a root of the goal tree.
//
// Thread-safety: one planner per thread (as any OMPL planner). Lifetime: the trees live until
// clear() or destruction; the solution path is a copy owned by the problem definition.
#pragma once

#include <ompl/base/Planner.h>
#include <ompl/datastructures/NearestNeighbors.h>

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace ugrasp::plan::detail {

class GrowthBiTrrt : public ompl::base::Planner {
 public:
  explicit GrowthBiTrrt(const ompl::base::SpaceInformationPtr& si);
  ~GrowthBiTrrt() override;

  /// Largest extension step (the space's distance); 0 = 0.2 × 0.175 × the space's extent, as
  /// OMPL's BiTRRT.
  double range = 0.0;
  /// T is multiplied by exp(temp_change_factor) after each failed transition test. > 0.
  double temp_change_factor = 0.1;
  double init_temperature = 100.0;
  /// A step longer than this is a frontier (exploration) step; 0 = 0.01 × the space's extent.
  double frontier_threshold = 0.0;
  /// Largest refinement-to-frontier node ratio, (0, 1].
  double frontier_node_ratio = 0.1;
  /// Motions of at least this cost are rejected outright.
  double cost_threshold = std::numeric_limits<double>::infinity();
  /// A connection is tried only toward a node within this distance of the other tree; 0 = 10 ×
  /// the space's longest valid segment, as OMPL's BiTRRT.
  double connection_range = 0.0;

  /// What happened during the last solve (instrumentation).
  struct Stats {
    std::uint64_t transition_tests = 0, transition_failures = 0, uphill_accepted = 0;
    std::uint64_t start_nodes = 0, goal_nodes = 0, iterations = 0;
    double final_temperature = 0.0, min_temperature = 0.0, max_temperature = 0.0;
    double best_cost = 0.0, worst_cost = 0.0;
  };
  const Stats& stats() const { return stats_; }

  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void clear() override;
  void setup() override;

 private:
  struct Node {
    ompl::base::State* state = nullptr;
    Node* parent = nullptr;
    double cost = 0.0;
  };
  using Tree = std::shared_ptr<ompl::NearestNeighbors<Node*>>;
  enum class Grow { kFailed, kAdvanced, kReached };

  Node* add(const ompl::base::State* s, Tree& tree, Node* parent);
  bool transition_test(double motion_cost);
  bool expansion_control(double step);
  Grow extend(Node* from, Tree& tree, ompl::base::State* toward, Node*& added);
  void free_trees();

  ompl::base::OptimizationObjectivePtr opt_;
  Tree start_, goal_;
  std::vector<Node*> nodes_;
  double max_step_ = 0.0, frontier_ = 0.0, connect_ = 0.0;
  double temp_ = 0.0, best_ = 0.0, worst_ = 0.0;
  std::uint64_t frontier_count_ = 1, nonfrontier_count_ = 1;
  Stats stats_;
};

}  // namespace ugrasp::plan::detail
