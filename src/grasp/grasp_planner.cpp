// Hand-pose feasibility and the robust score (include/ugrasp/grasp/grasp_planner.hpp).
#include "ugrasp/grasp/grasp_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "ugrasp/core/error.hpp"
#include "ugrasp/core/parallel.hpp"
#include "ugrasp/grasp/hand_geometry.hpp"

namespace ugrasp::grasp {

const char* to_string(ScoreMode mode) {
  return mode == ScoreMode::kRobust ? "robust" : "best-particle";
}

namespace {

// Whether bodies come closer than `clearance` to any environment box.
bool touches_environment(const std::vector<Body>& bodies, const std::vector<EnvironmentBox>& env,
                         double clearance) {
  for (const auto& e : env) {
    const Body box{e.name, -1, 0, WorldBox{e.pose, e.size}};
    for (const auto& b : bodies)
      if (body_distance(b, box) <= clearance) return true;
  }
  return false;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

GraspPlan plan_grasps(const GraspProblem& pb, const GraspPlannerOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!pb.robot) throw InputError("grasp", "no robot model");
  const robot::RobotModel& model = *pb.robot;
  const robot::KinematicChain* chain = model.find_chain(pb.arm_chain);
  if (!chain) throw InputError(model.file, "chains: no arm chain '" + pb.arm_chain + "'");
  const robot::Hand* hand = model.find_hand(pb.hand);
  if (!hand) throw InputError(model.file, "hands: no hand '" + pb.hand + "'");
  if (!hand->grasp())
    throw InputError(model.file,
                     "hands." + pb.hand + ".grasp: missing (approach, centre, postures)");
  if (!(o.clearance >= 0.0)) throw InputError("clearance", "must be >= 0");
  if (!(o.time_limit >= 0.0) || !std::isfinite(o.time_limit))
    throw InputError("time_limit", "must be >= 0 s and finite");
  const unsigned threads = resolve_threads(o.threads);

  GraspPlan plan;
  plan.most_likely = pb.most_likely;
  const GraspSimulator sim(*hand, pb.object, pb.environment, o.simulation);

  // 1. Candidates around the most likely pose (§4.1.1).
  const auto candidates = sample_hand_poses(pb.object, pb.most_likely, *hand->grasp(), o.poses);
  plan.counts.sampled = static_cast<int>(candidates.size());

  // The representatives of the distribution, or the best particle alone (step 4 below).
  if (o.mode == ScoreMode::kRobust) {
    plan.representatives = estimate::select_representatives(pb.particles, o.representatives);
  } else {
    plan.representatives.poses = {pb.most_likely};
    plan.representatives.weights = {1.0};
    plan.representatives.source = {0};
    plan.representatives.input_particles = pb.particles.size();
    plan.representatives.exact = true;
  }
  const auto& reps = plan.representatives;
  const std::size_t k = reps.poses.size();

  const robot::IkSolver ik(*chain, o.ik);
  robot::IkOptions ik_options = o.ik;
  if (pb.start_joints.size() == std::size_t(chain->num_joints()))
    ik_options.initial = Eigen::Map<const Eigen::VectorXd>(pb.start_joints.data(),
                                                           Eigen::Index(pb.start_joints.size()));
  const robot::JointVector open = hand->posture(hand->grasp()->open);
  // Steps 2-4 per block of candidates (one block without a time limit). Every candidate's
  // result depends on its index alone, so the blocking changes no grasp.
  const std::size_t block = o.time_limit > 0.0 ? kTimeLimitBlock : candidates.size();
  for (std::size_t lo = 0; lo < candidates.size(); lo += block) {
    if (lo > 0 && o.time_limit > 0.0 && seconds_since(t0) >= o.time_limit) {
      plan.time_limit_reached = true;
      plan.counts.not_examined = static_cast<int>(candidates.size() - lo);
      break;
    }
    const std::size_t n = std::min(block, candidates.size() - lo);
    // 2. Reachable (IK within the limits) and collision-free with the hand open.
    enum class Status { kUnreachable, kColliding, kFeasible };
    std::vector<Status> status(n, Status::kUnreachable);
    std::vector<robot::JointVector> joints(n);
    parallel_for(n, threads, [&](std::size_t b) {
      const std::size_t i = lo + b;
      robot::IkOptions io = ik_options;
      io.seed = o.ik.seed + i;  // per-candidate stream: independent of the thread count
      // One solution first (most poses need no other); more only when its arm collides.
      io.solutions = 1;
      robot::IkResult r = ik.solve(candidates[i].palm, io);
      if (!r.solved()) return;
      status[b] = Status::kColliding;
      const bool hand_hits = touches_environment(posed_hand(*hand, candidates[i].palm, open),
                                                 pb.environment, o.clearance);
      if (hand_hits) return;
      for (int pass = 0; pass < 2; ++pass) {
        for (const auto& s : r.solutions) {
          if (touches_environment(posed_chain(*chain, s.joints), pb.environment, o.clearance))
            continue;
          status[b] = Status::kFeasible;
          joints[b] = s.joints;
          return;
        }
        if (pass > 0 || o.ik.solutions <= 1) return;
        io.solutions = o.ik.solutions;
        r = ik.solve(candidates[i].palm, io);
      }
    });
    std::vector<std::size_t> feasible;  // indices into this block
    for (std::size_t b = 0; b < n; ++b) {
      if (status[b] == Status::kUnreachable) ++plan.counts.unreachable;
      if (status[b] == Status::kColliding) ++plan.counts.colliding;
      if (status[b] == Status::kFeasible) feasible.push_back(b);
    }
    plan.counts.scored += static_cast<int>(feasible.size());

    // 4. Eq. (7): one simulation per (pose, representative), each in its own slot.
    std::vector<std::uint8_t> success(feasible.size() * k, 0);
    parallel_for(success.size(), threads, [&](std::size_t m) {
      success[m] = sim.succeeds(candidates[lo + feasible[m / k]].palm, reps.poses[m % k]) ? 1 : 0;
    });
    std::vector<GraspOutcome> at_best(feasible.size());
    parallel_for(feasible.size(), threads, [&](std::size_t f) {
      at_best[f] = sim.simulate(candidates[lo + feasible[f]].palm, pb.most_likely);
    });
    for (std::size_t f = 0; f < feasible.size(); ++f) {
      Grasp g;
      g.pose = candidates[lo + feasible[f]];
      g.arm_joints = joints[feasible[f]];
      for (std::size_t j = 0; j < k; ++j)
        if (success[f * k + j]) {
          g.score += reps.weights[j];
          ++g.successes;
        }
      g.at_best = std::move(at_best[f]);
      plan.grasps.push_back(std::move(g));
    }
  }
  std::stable_sort(plan.grasps.begin(), plan.grasps.end(), [](const Grasp& a, const Grasp& b) {
    if (a.score != b.score) return a.score > b.score;
    return a.at_best.force_closure.epsilon > b.at_best.force_closure.epsilon;
  });
  plan.seconds = seconds_since(t0);
  return plan;
}

}  // namespace ugrasp::grasp
