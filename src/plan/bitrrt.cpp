// The bidirectional T-RRT with growth-direction transition tests (src/plan/bitrrt.hpp).
#include "bitrrt.hpp"

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/objectives/MechanicalWorkOptimizationObjective.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/tools/config/MagicConstants.h>
#include <ompl/tools/config/SelfConfig.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace ugrasp::plan::detail {

namespace ob = ompl::base;

GrowthBiTrrt::GrowthBiTrrt(const ob::SpaceInformationPtr& si)
    : ob::Planner(si, "BiTRRT(growth-direction)") {
  specs_.approximateSolutions = false;
  specs_.directed = true;
}

GrowthBiTrrt::~GrowthBiTrrt() { free_trees(); }

void GrowthBiTrrt::free_trees() {
  for (Node* n : nodes_) {
    si_->freeState(n->state);
    delete n;
  }
  nodes_.clear();
  if (start_) start_->clear();
  if (goal_) goal_->clear();
}

void GrowthBiTrrt::clear() {
  ob::Planner::clear();
  free_trees();
  stats_ = {};
}

void GrowthBiTrrt::setup() {
  ob::Planner::setup();
  ompl::tools::SelfConfig sc(si_, getName());
  max_step_ = range;
  if (!(max_step_ > 0.0)) {
    sc.configurePlannerRange(max_step_);
    max_step_ *= ompl::magic::COST_MAX_MOTION_LENGTH_AS_SPACE_EXTENT_FRACTION;
  }
  frontier_ = frontier_threshold > 0.0 ? frontier_threshold : 0.01 * si_->getMaximumExtent();
  connect_ = connection_range > 0.0 ? connection_range
                                    : 10.0 * si_->getStateSpace()->getLongestValidSegmentLength();
  const auto distance = [this](const Node* a, const Node* b) {
    return si_->distance(a->state, b->state);
  };
  for (Tree* t : {&start_, &goal_}) {
    if (!*t) t->reset(ompl::tools::SelfConfig::getDefaultNearestNeighbors<Node*>(this));
    (*t)->setDistanceFunction(distance);
  }
  if (pdef_ && pdef_->hasOptimizationObjective())
    opt_ = pdef_->getOptimizationObjective();
  else
    opt_ = std::make_shared<ob::MechanicalWorkOptimizationObjective>(si_);
}

GrowthBiTrrt::Node* GrowthBiTrrt::add(const ob::State* s, Tree& tree, Node* parent) {
  auto* n = new Node;
  n->state = si_->cloneState(s);
  n->parent = parent;
  n->cost = opt_->stateCost(n->state).value();
  nodes_.push_back(n);
  if (nodes_.size() == 1) best_ = worst_ = n->cost;
  best_ = std::min(best_, n->cost);
  worst_ = std::max(worst_, n->cost);
  tree->add(n);
  ++(tree == start_ ? stats_.start_nodes : stats_.goal_nodes);
  return n;
}

bool GrowthBiTrrt::transition_test(double dc) {
  ++stats_.transition_tests;
  if (!(dc < cost_threshold)) {
    ++stats_.transition_failures;
    return false;
  }
  if (dc < 1e-4) return true;
  if (std::exp(-dc / temp_) > 0.5) {
    const double range_seen = worst_ - best_;
    if (std::abs(range_seen) > 1e-4) temp_ /= std::exp(dc / (0.1 * range_seen));
    ++stats_.uphill_accepted;
    stats_.min_temperature = std::min(stats_.min_temperature, temp_);
    return true;
  }
  temp_ *= std::exp(temp_change_factor);
  ++stats_.transition_failures;
  stats_.max_temperature = std::max(stats_.max_temperature, temp_);
  return false;
}

bool GrowthBiTrrt::expansion_control(double step) {
  if (step > frontier_) {
    ++frontier_count_;
    return true;
  }
  if (double(nonfrontier_count_) / double(frontier_count_) > frontier_node_ratio) return false;
  ++nonfrontier_count_;
  return true;
}

// One step from `from` toward `toward` (left unchanged), at most max_step_ long; the edge is
// tested from the tree's node to the new state, whichever tree it is.
GrowthBiTrrt::Grow GrowthBiTrrt::extend(Node* from, Tree& tree, ob::State* toward, Node*& added) {
  double d = si_->distance(from->state, toward);
  const ob::State* target = toward;
  ob::State* scratch = nullptr;
  if (d > max_step_) {
    scratch = si_->allocState();
    si_->getStateSpace()->interpolate(from->state, toward, max_step_ / d, scratch);
    target = scratch;
    d = max_step_;
  }
  const bool ok = si_->checkMotion(from->state, target) &&
                  transition_test(opt_->motionCost(from->state, target).value()) &&
                  expansion_control(d);
  if (ok) added = add(target, tree, from);
  const bool reached = scratch == nullptr;
  if (scratch) si_->freeState(scratch);
  if (!ok) return Grow::kFailed;
  return reached ? Grow::kReached : Grow::kAdvanced;
}

ob::PlannerStatus GrowthBiTrrt::solve(const ob::PlannerTerminationCondition& ptc) {
  checkValidity();
  if (!dynamic_cast<ob::GoalSampleableRegion*>(pdef_->getGoal().get()))
    return ob::PlannerStatus::INVALID_GOAL;
  free_trees();
  stats_ = {};
  temp_ = init_temperature;
  stats_.min_temperature = stats_.max_temperature = temp_;
  frontier_count_ = nonfrontier_count_ = 1;
  while (const ob::State* s = pis_.nextStart()) add(s, start_, nullptr);
  if (start_->size() == 0) return ob::PlannerStatus::INVALID_START;
  while (const ob::State* s = pis_.nextGoal()) add(s, goal_, nullptr);
  if (goal_->size() == 0) return ob::PlannerStatus::INVALID_GOAL;

  const ob::StateSamplerPtr sampler = si_->allocStateSampler();
  Node query;
  query.state = si_->allocState();
  Tree* tree = &start_;
  Tree* other = &goal_;
  bool solved = false;
  while (!solved && !ptc) {
    ++stats_.iterations;
    sampler->sampleUniform(query.state);
    Node* added = nullptr;
    if (extend((*tree)->nearest(&query), *tree, query.state, added) != Grow::kFailed) {
      Node* near = (*other)->nearest(added);
      if (si_->distance(near->state, added->state) <= connect_) {
        Grow g = Grow::kAdvanced;
        Node* next = near;
        while (g == Grow::kAdvanced && !ptc) {
          Node* step = nullptr;
          g = extend(next, *other, added->state, step);
          if (g != Grow::kFailed) next = step;
        }
        if (g == Grow::kReached) {
          // `added` and `next` hold the same state: keep one of them.
          Node* s_end = tree == &start_ ? added : next;
          Node* g_end = tree == &start_ ? next : added;
          std::vector<const ob::State*> first;
          for (Node* n = s_end; n; n = n->parent) first.push_back(n->state);
          auto path = std::make_shared<ompl::geometric::PathGeometric>(si_);
          for (auto it = first.rbegin(); it != first.rend(); ++it) path->append(*it);
          for (Node* n = g_end->parent; n; n = n->parent) path->append(n->state);
          pdef_->addSolutionPath(path, false, 0.0, getName());
          solved = true;
        }
      }
    }
    std::swap(tree, other);
  }
  si_->freeState(query.state);
  stats_.final_temperature = temp_;
  stats_.best_cost = best_;
  stats_.worst_cost = worst_;
  return solved ? ob::PlannerStatus::EXACT_SOLUTION : ob::PlannerStatus::TIMEOUT;
}

}  // namespace ugrasp::plan::detail
