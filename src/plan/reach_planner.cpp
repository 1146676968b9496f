// The reach planner (include/ugrasp/plan/reach_planner.hpp): OMPL set-up, goals, cost-aware
// shortcutting and the path's statistics.
#include "ugrasp/plan/reach_planner.hpp"

#include "bitrrt.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/objectives/MechanicalWorkOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <unordered_map>

#include "ugrasp/core/error.hpp"
#include "ugrasp/core/parallel.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/robot/ik.hpp"

namespace ugrasp::plan {

const char* to_string(PlannerKind kind) {
  switch (kind) {
    case PlannerKind::kBiTrrt:
      return "bitrrt";
    case PlannerKind::kOmplBiTrrt:
      return "ompl-bitrrt";
    case PlannerKind::kRrtConnect:
      break;
  }
  return "rrtconnect";
}

namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using Clock = std::chrono::steady_clock;
using robot::JointVector;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// c(q) behind a cache keyed by the exact joint values: BiTRRT evaluates each stored state's cost
// several times (transition tests on both ends, then again when the motion is added).
class CostCache {
 public:
  explicit CostCache(const ReachCost& cost) : cost_(cost) {}

  double operator()(const JointVector& q) {
    Key k;
    k.n = int(q.size());
    for (int i = 0; i < k.n; ++i) k.v[std::size_t(i)] = q[i];
    const auto it = map_.find(k);
    if (it != map_.end()) return it->second;
    const auto t0 = Clock::now();
    const double c = cost_.cost(q);
    seconds_ += seconds_since(t0);
    ++calls_;
    if (map_.size() > 2'000'000) map_.clear();
    map_.emplace(k, c);
    return c;
  }
  std::uint64_t calls() const { return calls_; }
  double seconds() const { return seconds_; }

 private:
  struct Key {
    std::array<double, robot::kMaxJoints> v{};
    int n = 0;
    bool operator==(const Key& o) const {
      return n == o.n && std::memcmp(v.data(), o.v.data(), sizeof(double) * std::size_t(n)) == 0;
    }
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the bits
      for (int i = 0; i < k.n; ++i) {
        std::uint64_t b;
        std::memcpy(&b, &k.v[std::size_t(i)], sizeof b);
        h = (h ^ b) * 1099511628211ull;
        h ^= h >> 29;
      }
      return std::size_t(h);
    }
  };
  const ReachCost& cost_;
  std::unordered_map<Key, double, Hash> map_;
  std::uint64_t calls_ = 0;
  double seconds_ = 0.0;
};

JointVector to_joints(const ob::State* s, int n) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  JointVector q(n);
  for (int i = 0; i < n; ++i) q[i] = v->values[i];
  return q;
}

void from_joints(const JointVector& q, ob::State* s) {
  auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  for (Eigen::Index i = 0; i < q.size(); ++i) v->values[i] = q[i];
}

// Eq. (10) as OMPL's state cost; motionCost stays MechanicalWorkOptimizationObjective's.
class ReachObjective : public ob::MechanicalWorkOptimizationObjective {
 public:
  ReachObjective(const ob::SpaceInformationPtr& si, CostCache& cache)
      : ob::MechanicalWorkOptimizationObjective(si),
        cache_(cache),
        n_(int(si->getStateDimension())) {
    description_ = "ugrasp reach cost (Eq. 10) as mechanical work";
  }
  ob::Cost stateCost(const ob::State* s) const override {
    return ob::Cost(cache_(to_joints(s, n_)));
  }

 private:
  CostCache& cache_;
  int n_;
};

// The space's sampler with its RNG seeded from the options (OMPL's default seeds every RNG from
// a process-wide generator).
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed)
      : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

void check_options(const ReachPlannerOptions& o) {
  const std::string w = "plan options";
  const auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  if (!(o.time_limit > 0.0 && o.time_limit <= 3600.0))
    throw InputError(w, "time_limit: must be in (0, 3600] s");
  if (!in(o.range, 0.0, 10.0)) throw InputError(w, "range: must be in [0, 10] rad");
  if (!(o.validity_resolution > 0.0 && o.validity_resolution <= 0.1))
    throw InputError(w, "validity_resolution: must be in (0, 0.1]");
  if (!in(o.clearance, 0.0, 0.1)) throw InputError(w, "clearance: must be in [0, 0.1] m");
  if (!in(o.pregrasp_distance, 0.0, 0.3))
    throw InputError(w, "pregrasp_distance: must be in [0, 0.3] m");
  if (o.pregrasp_solutions < 1 || o.pregrasp_solutions > 20)
    throw InputError(w, "pregrasp_solutions: must be in [1, 20]");
  if (!(o.approach_max_deviation > 0.0)) throw InputError(w, "approach_max_deviation: must be > 0");
  if (o.max_grasps < 1 || o.max_grasps > 1000)
    throw InputError(w, "max_grasps: must be in [1, 1000]");
  if (o.threads > 1024) throw InputError(w, "threads: must be in [0, 1024]");
  if (o.shortcut_attempts < 0 || o.shortcut_attempts > 100000)
    throw InputError(w, "shortcut_attempts: must be in [0, 100000]");
  if (!(o.cost_step > 0.0 && o.cost_step <= 1.0))
    throw InputError(w, "cost_step: must be in (0, 1] rad");
  const auto& b = o.bitrrt;
  if (b.nfail_max < 1) throw InputError(w, "nfail_max: must be >= 1");
  if (!(b.init_temperature > 0.0 && std::isfinite(b.init_temperature)))
    throw InputError(w, "init_temperature: must be > 0");
  if (!(b.frontier_threshold >= 0.0)) throw InputError(w, "frontier_threshold: must be >= 0");
  if (!(b.frontier_node_ratio > 0.0 && b.frontier_node_ratio <= 1.0))
    throw InputError(w, "frontier_node_ratio: must be in (0, 1]");
  if (!(b.cost_threshold > 0.0)) throw InputError(w, "cost_threshold: must be > 0");
}

// Straight joint-space segments: points a + t (b − a), at most `step` apart, both ends included.
std::vector<JointVector> subdivide(const JointVector& a, const JointVector& b, double step) {
  const int n = std::max(1, int(std::ceil((b - a).norm() / step)));
  std::vector<JointVector> out;
  out.reserve(std::size_t(n) + 1);
  for (int k = 0; k <= n; ++k)
    out.push_back(k == n ? b : JointVector(a + (b - a) * (double(k) / n)));
  return out;
}

struct Context {
  const robot::KinematicChain& chain;
  const ReachCost& cost;
  const ReachPlannerOptions& o;
  CostCache& cache;
  double validity_step;  // rad
  Pose most_likely;      // the object there is an obstacle, except on the approach

  bool valid(const JointVector& q, bool with_object = true) const {
    return chain.is_feasible(q) && cost.collision_clearance(q) > o.clearance &&
           (!with_object || !o.avoid_most_likely ||
            cost.object_distance(q, most_likely) > o.clearance);
  }
  bool motion_valid(const JointVector& a, const JointVector& b, bool with_object = true) const {
    for (const auto& q : subdivide(a, b, validity_step))
      if (!valid(q, with_object)) return false;
    return true;
  }
};

// Motion checks every validity step, independent of OMPL's validity-checking resolution: BiTRRT
// only tries to connect its trees when they are within 10 × OMPL's longest valid segment
// (BiTRRT::setup, OMPL 1.5.2), so a fine OMPL resolution would also stop the trees connecting.
class StepMotionValidator : public ob::MotionValidator {
 public:
  StepMotionValidator(const ob::SpaceInformationPtr& si, const Context& ctx)
      : ob::MotionValidator(si), ctx_(ctx), n_(int(si->getStateDimension())) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = ctx_.motion_valid(to_joints(s1, n_), to_joints(s2, n_));
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const JointVector a = to_joints(s1, n_), b = to_joints(s2, n_);
    const auto qs = subdivide(a, b, ctx_.validity_step);
    for (std::size_t k = 1; k < qs.size(); ++k) {
      if (!ctx_.valid(qs[k])) {
        const double t = double(k - 1) / double(qs.size() - 1);
        if (last_valid.first) from_joints(qs[k - 1], last_valid.first);
        last_valid.second = t;
        ++invalid_;
        return false;
      }
    }
    ++valid_;
    return true;
  }

 private:
  const Context& ctx_;
  int n_;
};

// Costs along a polyline sampled at most cost_step apart: the points and their costs.
struct Sampled {
  std::vector<JointVector> q;
  std::vector<double> c;
};

Sampled densify(const std::vector<JointVector>& path, double step, CostCache& cache) {
  Sampled s;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    auto seg = subdivide(path[i], path[i + 1], step);
    for (std::size_t k = (i == 0 ? 0 : 1); k < seg.size(); ++k) s.q.push_back(std::move(seg[k]));
  }
  if (path.size() == 1) s.q.push_back(path[0]);
  for (const auto& q : s.q) s.c.push_back(cache(q));
  return s;
}

double work_of(const std::vector<double>& c, std::size_t i, std::size_t j) {
  double w = 0.0;
  for (std::size_t k = i; k < j; ++k) w += std::max(0.0, c[k + 1] - c[k]);
  return w;
}

double length_of(const std::vector<JointVector>& q, std::size_t i, std::size_t j) {
  double l = 0.0;
  for (std::size_t k = i; k < j; ++k) l += (q[k + 1] - q[k]).norm();
  return l;
}

// Length-weighted mean cost of the sampled part i..j (trapezoid rule).
double mean_of(const Sampled& s, std::size_t i, std::size_t j) {
  double integral = 0.0, length = 0.0;
  for (std::size_t k = i; k < j; ++k) {
    const double l = (s.q[k + 1] - s.q[k]).norm();
    integral += 0.5 * (s.c[k] + s.c[k + 1]) * l;
    length += l;
  }
  return length > 0.0 ? integral / length : s.c[i];
}

// Cost-aware shortcutting on the sampled path (header comment).
void shortcut(Sampled& s, const Context& ctx, int attempts, Rng& rng, int& tried, int& accepted) {
  for (int a = 0; a < attempts && s.q.size() > 2; ++a) {
    const std::size_t n = s.q.size();
    std::size_t i = std::size_t(rng.next_u64() % n), j = std::size_t(rng.next_u64() % n);
    if (i > j) std::swap(i, j);
    if (j < i + 2) continue;
    ++tried;
    const double old_len = length_of(s.q, i, j);
    if ((s.q[j] - s.q[i]).norm() >= old_len - 1e-9) continue;
    // The replaced part's largest cost first: the candidate's costs are evaluated only until
    // one exceeds it (most shortcuts fail there; the outcome is the same).
    const double old_max = *std::max_element(s.c.begin() + long(i), s.c.begin() + long(j) + 1);
    Sampled cand;
    cand.q = subdivide(s.q[i], s.q[j], ctx.o.cost_step);
    bool higher = false;
    for (const auto& q : cand.q) {
      cand.c.push_back(ctx.cache(q));
      if (cand.c.back() > old_max) {
        higher = true;
        break;
      }
    }
    if (higher) continue;
    if (work_of(cand.c, 0, cand.c.size() - 1) > work_of(s.c, i, j)) continue;
    if (mean_of(cand, 0, cand.q.size() - 1) > mean_of(s, i, j)) continue;
    if (!ctx.motion_valid(s.q[i], s.q[j])) continue;
    ++accepted;
    Sampled out;
    out.q.assign(s.q.begin(), s.q.begin() + long(i));
    out.c.assign(s.c.begin(), s.c.begin() + long(i));
    out.q.insert(out.q.end(), cand.q.begin(), cand.q.end());
    out.c.insert(out.c.end(), cand.c.begin(), cand.c.end());
    out.q.insert(out.q.end(), s.q.begin() + long(j) + 1, s.q.end());
    out.c.insert(out.c.end(), s.c.begin() + long(j) + 1, s.c.end());
    s = std::move(out);
  }
}

// terms(q) of every point, spread over threads (ReachCost is thread-safe; slot k per point).
std::vector<CostTerms> terms_of(const std::vector<JointVector>& qs, const ReachCost& cost,
                                unsigned threads) {
  std::vector<CostTerms> t(qs.size());
  parallel_for(qs.size(), threads, [&](std::size_t k) { t[k] = cost.terms(qs[k]); });
  return t;
}

PathStats stats_of(const Sampled& s, const ReachCost& cost, unsigned threads) {
  const std::vector<CostTerms> terms = terms_of(s.q, cost, threads);
  PathStats st;
  st.min_obstacle_clearance = st.min_object_clearance = st.min_hypotheses_clearance =
      std::numeric_limits<double>::infinity();
  double integral = 0.0;
  for (std::size_t k = 0; k < s.q.size(); ++k) {
    st.max_cost = std::max(st.max_cost, s.c[k]);
    if (k + 1 < s.q.size()) {
      const double l = (s.q[k + 1] - s.q[k]).norm();
      st.length += l;
      integral += 0.5 * (s.c[k] + s.c[k + 1]) * l;
    }
    const CostTerms& t = terms[k];
    st.min_obstacle_clearance = std::min(st.min_obstacle_clearance, t.obstacle_distance);
    st.min_object_clearance = std::min(st.min_object_clearance, t.first_hypothesis_distance);
    st.min_hypotheses_clearance =
        std::min(st.min_hypotheses_clearance, t.nearest_hypothesis_distance);
  }
  st.work = s.c.empty() ? 0.0 : work_of(s.c, 0, s.c.size() - 1);
  st.mean_cost = st.length > 0.0 ? integral / st.length : (s.c.empty() ? 0.0 : s.c[0]);
  return st;
}

// A pre-grasp goal: the configuration and its approach segment to the grasp's arm joints.
struct Goal {
  JointVector q;
  std::vector<JointVector> approach;  // pre-grasp → grasp, cost_step apart
};

// Largest distance of the palm from the segment p0-p1 along the joint-space segment.
double approach_deviation(const robot::KinematicChain& chain, const std::vector<JointVector>& qs,
                          const Vec3& p0, const Vec3& p1) {
  const Vec3 d = p1 - p0;
  double worst = 0.0;
  for (const auto& q : qs) {
    const Vec3 p = chain.tip(q).translation();
    const double t =
        d.squaredNorm() > 0 ? std::clamp((p - p0).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    worst = std::max(worst, (p0 + t * d - p).norm());
  }
  return worst;
}

std::vector<Goal> pregrasp_goals(const GraspTarget& g, const Context& ctx, std::string& why) {
  const robot::KinematicChain& chain = ctx.chain;
  const ReachPlannerOptions& o = ctx.o;
  Pose pre = g.palm;
  pre.translation -= o.pregrasp_distance * g.approach;
  robot::IkOptions ik;
  ik.solutions = o.pregrasp_solutions;
  ik.initial = g.arm_joints;
  ik.seed = o.seed;
  const robot::IkResult r = robot::solve_ik(chain, pre, ik);
  if (!r.solved()) {
    why = "pre-grasp pose unreachable (IK)";
    return {};
  }
  std::vector<Goal> goals;
  int invalid = 0, blocked = 0, crooked = 0;
  for (const auto& s : r.solutions) {
    if (!ctx.valid(s.joints)) {
      ++invalid;
      continue;
    }
    if (!ctx.motion_valid(s.joints, g.arm_joints, false)) {
      ++blocked;
      continue;
    }
    auto seg = subdivide(s.joints, g.arm_joints, std::min(o.cost_step, ctx.validity_step));
    if (approach_deviation(chain, seg, pre.translation, g.palm.translation) >
        o.approach_max_deviation) {
      ++crooked;
      continue;
    }
    goals.push_back({s.joints, subdivide(s.joints, g.arm_joints, o.cost_step)});
  }
  if (goals.empty())
    why = std::to_string(r.solutions.size()) +
          " pre-grasp IK solutions: " + std::to_string(invalid) + " in collision, " +
          std::to_string(blocked) + " with a colliding approach, " + std::to_string(crooked) +
          " whose approach strays from the line";
  return goals;
}

// One tree search from `start` to the goals in `time_limit` seconds: the planner's path (empty
// when none was found), with what the search did.
struct Search {
  std::vector<JointVector> path;
  double seconds = 0.0;
  TreeStats tree;
  std::string planner, status;
};

Search search(const ob::SpaceInformationPtr& si, const JointVector& start,
              const std::vector<Goal>& goals, const ReachPlannerOptions& o, double time_limit,
              CostCache& cache) {
  const auto space = si->getStateSpace();
  const int n = int(si->getStateDimension());
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  {
    ob::ScopedState<> s(space);
    from_joints(start, s.get());
    pdef->addStartState(s);
  }
  auto goal = std::make_shared<ob::GoalStates>(si);
  for (const auto& g : goals) {
    ob::ScopedState<> s(space);
    from_joints(g.q, s.get());
    goal->addState(s);
  }
  pdef->setGoal(goal);
  pdef->setOptimizationObjective(std::make_shared<ReachObjective>(si, cache));

  ob::PlannerPtr planner;
  std::shared_ptr<detail::GrowthBiTrrt> growth;
  if (o.planner == PlannerKind::kBiTrrt) {
    growth = std::make_shared<detail::GrowthBiTrrt>(si);
    growth->temp_change_factor = std::log(2.0) / o.bitrrt.nfail_max;
    growth->init_temperature = o.bitrrt.init_temperature;
    growth->frontier_threshold = o.bitrrt.frontier_threshold;
    growth->frontier_node_ratio = o.bitrrt.frontier_node_ratio;
    growth->cost_threshold = o.bitrrt.cost_threshold;
    growth->range = o.range;
    planner = growth;
  } else if (o.planner == PlannerKind::kOmplBiTrrt) {
    auto p = std::make_shared<og::BiTRRT>(si);
    p->setTempChangeFactor(std::log(2.0) / o.bitrrt.nfail_max);
    p->setInitTemperature(o.bitrrt.init_temperature);
    p->setFrontierThreshold(o.bitrrt.frontier_threshold);
    p->setFrontierNodeRatio(o.bitrrt.frontier_node_ratio);
    p->setCostThreshold(o.bitrrt.cost_threshold);
    if (o.range > 0.0) p->setRange(o.range);
    planner = p;
  } else {
    auto p = std::make_shared<og::RRTConnect>(si);
    if (o.range > 0.0) p->setRange(o.range);
    planner = p;
  }
  planner->setProblemDefinition(pdef);
  planner->setup();
  Search out;
  out.planner = planner->getName();
  const auto tp = Clock::now();
  const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(time_limit));
  out.seconds = seconds_since(tp);
  out.status = status.asString();
  if (growth) {
    const auto& g = growth->stats();
    out.tree = {true,
                g.iterations,
                g.start_nodes,
                g.goal_nodes,
                g.transition_tests,
                g.transition_failures,
                g.uphill_accepted,
                g.final_temperature,
                g.min_temperature,
                g.max_temperature};
  }
  if (status == ob::PlannerStatus::EXACT_SOLUTION) {
    const auto& path = *pdef->getSolutionPath()->as<og::PathGeometric>();
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
      out.path.push_back(to_joints(path.getState(i), n));
  }
  return out;
}

void global_ompl_setup(std::uint32_t seed) {
  static std::once_flag once;
  std::call_once(once, [seed] {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(seed);
  });
}

}  // namespace

ReachPath plan_reach(const ReachProblem& pb, const ReachPlannerOptions& o) {
  const auto t0 = Clock::now();
  check_options(o);
  if (!pb.robot) throw InputError("plan", "no robot model");
  const robot::RobotModel& model = *pb.robot;
  const robot::KinematicChain* chain_ptr = model.find_chain(pb.arm_chain);
  if (!chain_ptr) throw InputError(model.file, "chains: no arm chain '" + pb.arm_chain + "'");
  const robot::Hand* hand = model.find_hand(pb.hand);
  if (!hand) throw InputError(model.file, "hands: no hand '" + pb.hand + "'");
  if (!hand->grasp()) throw InputError(model.file, "hands." + pb.hand + ".grasp: missing");
  const robot::KinematicChain& chain = *chain_ptr;
  const int n = chain.num_joints();

  // Start and grasps.
  if (int(pb.start_joints.size()) != n)
    throw InputError(pb.start_source, "start_joints: chain " + chain.name() + " takes " +
                                          std::to_string(n) + " values, got " +
                                          std::to_string(pb.start_joints.size()));
  JointVector start(n);
  for (int i = 0; i < n; ++i) start[i] = pb.start_joints[std::size_t(i)];
  if (chain.joint_limit_violation(start) > 1e-9)
    throw InputError(pb.start_source,
                     "start_joints: outside the joint limits of " + chain.name() + " by " +
                         std::to_string(chain.joint_limit_violation(start)) + " rad");
  if (chain.constraint_violation(start) > 1e-9)
    throw InputError(pb.start_source,
                     "start_joints: violates the linear joint constraints of " + chain.name() +
                         " by " + std::to_string(chain.constraint_violation(start)) + " rad");
  if (pb.grasps.empty()) throw InputError(pb.grasps_source, "grasps: empty");
  for (std::size_t i = 0; i < pb.grasps.size(); ++i)
    if (pb.grasps[i].arm_joints.size() != n)
      throw InputError(pb.grasps_source, "grasps[" + std::to_string(i) + "].arm_joints: chain " +
                                             chain.name() + " takes " + std::to_string(n) +
                                             " values, got " +
                                             std::to_string(pb.grasps[i].arm_joints.size()));
  if (pb.particles.empty()) throw InputError("plan", "no particles");

  // The cost over K representatives of the particle set.
  const estimate::RepresentativeSet reps =
      estimate::select_representatives(pb.particles, o.representatives);
  const ReachCost cost(chain, hand, hand->posture(hand->grasp()->open), pb.object, reps.poses,
                       reps.weights, pb.environment, o.cost);
  CostCache cache(cost);

  global_ompl_setup(o.seed);
  auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(n));
  ob::RealVectorBounds bounds(static_cast<unsigned>(n));
  for (int i = 0; i < n; ++i) {
    bounds.setLow(unsigned(i), chain.lower()[i]);
    bounds.setHigh(unsigned(i), chain.upper()[i]);
  }
  space->setBounds(bounds);
  auto samplers = std::make_shared<std::uint32_t>(0);
  const std::uint32_t seed = o.seed;
  space->setStateSamplerAllocator([seed, samplers](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, seed + (*samplers)++);
  });
  const double extent = space->getMaximumExtent();
  const Context ctx{chain, cost, o, cache, o.validity_resolution * extent, reps.poses.front()};

  const double start_clearance = cost.collision_clearance(start);
  if (!(start_clearance > o.clearance))
    throw InputError(pb.start_source, "start_joints: in collision (clearance " +
                                          std::to_string(start_clearance) + " m)");

  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&ctx, n](const ob::State* s) { return ctx.valid(to_joints(s, n)); });
  si->setMotionValidator(std::make_shared<StepMotionValidator>(si, ctx));
  si->setup();

  // Grasps best first: goals for a batch of `threads` grasps at a time (IK in parallel), then a
  // search of each grasp with goals in its time share until one is reached.
  ReachPath out;
  out.representatives = int(reps.poses.size());
  out.extent = extent;
  const unsigned threads = resolve_threads(o.threads);
  std::vector<Goal> goals;
  std::vector<JointVector> raw;
  double remaining = o.time_limit;
  int searched = 0;
  std::string failures;
  for (std::size_t b = 0; b < pb.grasps.size() && raw.empty() && searched < o.max_grasps;
       b += threads) {
    const std::size_t nb = std::min<std::size_t>(threads, pb.grasps.size() - b);
    std::vector<std::vector<Goal>> batch(nb);
    std::vector<std::string> why(nb);
    parallel_for(nb, threads,
                 [&](std::size_t k) { batch[k] = pregrasp_goals(pb.grasps[b + k], ctx, why[k]); });
    for (std::size_t k = 0; k < nb && raw.empty() && searched < o.max_grasps; ++k) {
      GraspAttempt at;
      at.index = int(b + k);
      at.goal_states = int(batch[k].size());
      if (batch[k].empty()) {
        at.outcome = why[k];
      } else {
        at.time_share = remaining / double(o.max_grasps - searched);
        ++searched;
        const Search r = search(si, start, batch[k], o, at.time_share, cache);
        at.planning_seconds = r.seconds;
        out.planning_seconds += r.seconds;
        remaining = std::max(0.0, remaining - r.seconds);
        out.tree = r.tree;
        if (r.path.empty()) {
          at.outcome = "no path within its time share of " + std::to_string(at.time_share) +
                       " s (" + r.planner + ": " + r.status + ")";
        } else {
          at.reached = true;
          at.outcome = "reached";
          raw = r.path;
          goals = std::move(batch[k]);
          out.grasp_index = at.index;
          out.goal_states = at.goal_states;
        }
      }
      if (!at.reached) {
        out.skipped.push_back("grasps[" + std::to_string(at.index) + "]: " + at.outcome);
        failures += " " + out.skipped.back() + ";";
      }
      out.attempts.push_back(std::move(at));
    }
  }
  if (raw.empty()) {
    out.total_seconds = seconds_since(t0);
    throw ReachNotFound(std::string(searched == 0 ? "no grasp has a valid pre-grasp configuration"
                                                  : "no grasp reached") +
                            " (" + std::to_string(out.attempts.size()) + " of " +
                            std::to_string(pb.grasps.size()) + " tried, " +
                            std::to_string(searched) + " searched within " +
                            std::to_string(o.time_limit) + " s):" + failures,
                        out, searched > 0);
  }

  // The planned part, its post-processing, then the approach of the goal it reached.
  const auto tpp = Clock::now();
  out.raw_states = int(raw.size());
  std::size_t reached = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t g = 0; g < goals.size(); ++g) {
    const double d = (goals[g].q - raw.back()).norm();
    if (d < best) best = d, reached = g;
  }
  raw.back() = goals[reached].q;
  Sampled s = densify(raw, o.cost_step, cache);
  out.raw_stats = stats_of(s, cost, threads);
  Rng rng(o.seed);
  shortcut(s, ctx, o.shortcut_attempts, rng, out.shortcuts_tried, out.shortcuts_accepted);
  out.stats = stats_of(s, cost, threads);

  const auto& approach = goals[reached].approach;
  std::vector<JointVector> qs = s.q;
  qs.insert(qs.end(), approach.begin() + 1, approach.end());
  const std::vector<CostTerms> terms = terms_of(qs, cost, threads);
  for (std::size_t k = 0; k < qs.size(); ++k)
    out.waypoints.push_back({qs[k], terms[k].cost, terms[k].obstacle_distance,
                             terms[k].first_hypothesis_distance,
                             terms[k].nearest_hypothesis_distance, k >= s.q.size()});
  out.pregrasp_waypoint = int(s.q.size()) - 1;
  out.approach_length = length_of(approach, 0, approach.size() - 1);
  out.postprocess_seconds = seconds_since(tpp);
  out.cost_calls = cache.calls();
  out.cost_seconds = cache.seconds();
  out.representatives = int(reps.poses.size());
  out.extent = extent;
  out.total_seconds = seconds_since(t0);
  return out;
}

}  // namespace ugrasp::plan
