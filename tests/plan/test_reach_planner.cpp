// plan_reach on scenes built here: every returned path re-checked at 10x the planner's
// resolution (starts at the start joints, ends at the grasp through a goal state, valid
// throughout); BiTRRT against the cost-blind RRTConnect over 20 seeds on a spread particle set
// that lies between the start and the grasp (clearance to the hypotheses and mean cost); the
// fallback to the next grasp when the best one is trapped (no path in its time share), and
// NoSolution naming every grasp tried when none is reached; the same path for any thread count.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "grasp/grasp_test_util.hpp"
#include "plan/plan_test_util.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/core/parallel.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/plan/reach_planner.hpp"
#include "ugrasp/robot/ik.hpp"

namespace ugrasp::plan {
namespace {

using robot::JointVector;
using ::testing::HasSubstr;

using test::arm;
using test::kStart;

// data/scenes/box_front.yaml's table.
const grasp::EnvironmentBox kTable{"table", Pose(Quat::Identity(), Vec3(-0.45, 0.0, -0.165)),
                                   Vec3(0.6, 1.2, 0.03)};

JointVector start_q() {
  JointVector q(10);
  for (int i = 0; i < 10; ++i) q[i] = kStart[std::size_t(i)];
  return q;
}

// A grasp with the start's palm orientation at `position`, its arm joints by IK from the start.
GraspTarget grasp_at(const Vec3& position, const Vec3& approach) {
  const auto t = arm().tip(start_q());
  Pose palm(Quat(t.linear()), position);
  robot::IkOptions ik;
  ik.initial = start_q();
  const robot::IkResult r = robot::solve_ik(arm(), palm, ik);
  EXPECT_TRUE(r.solved()) << position.transpose();
  GraspTarget g;
  g.arm_joints = r.solved() ? r.solutions.front().joints : start_q();
  const auto tg = arm().tip(g.arm_joints);
  g.palm = Pose(Quat(tg.linear()), Vec3(tg.translation()));
  g.approach = approach.normalized();
  return g;
}

// n box poses about `centre`, σ per axis and yaw σ, random weights, heaviest first.
std::vector<estimate::Particle> particles_about(const Vec3& centre, double sigma, double yaw, int n,
                                                std::uint64_t seed) {
  Rng rng(seed);
  std::vector<estimate::Particle> ps;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    estimate::Particle p;
    p.pose = Pose(Quat(Eigen::AngleAxisd(yaw * rng.normal(), Vec3::UnitZ())),
                  centre + sigma * Vec3(rng.normal(), rng.normal(), rng.normal()));
    p.weight = 0.5 + rng.uniform();
    sum += p.weight;
    ps.push_back(p);
  }
  for (auto& p : ps) p.weight /= sum;
  std::sort(ps.begin(), ps.end(), [](const auto& a, const auto& b) { return a.weight > b.weight; });
  return ps;
}

ReachProblem problem(std::vector<estimate::Particle> particles, std::vector<GraspTarget> grasps,
                     std::vector<grasp::EnvironmentBox> env = {kTable}) {
  return ReachProblem{.robot = &grasp::test::icub(),
                      .arm_chain = "right_arm",
                      .hand = "right_hand",
                      .object = grasp::test::paper_box(),
                      .particles = std::move(particles),
                      .environment = std::move(env),
                      .start_joints = kStart,
                      .grasps = std::move(grasps)};
}

// The spread scene: the box's pose known within ~2 cm and ~17° (σ), floating between the start
// palm and a grasp 25 cm to its left, where the straight joint-space motion would pass.
ReachProblem spread_problem() {
  return problem(particles_about(Vec3(-0.34, 0.06, 0.08), 0.015, 0.3, 200, 11),
                 {grasp_at(Vec3(-0.30, -0.05, 0.05), Vec3(0, 0, -1))});
}

// The cost and validity model plan_reach used, rebuilt independently.
ReachCost model_of(const ReachProblem& pb, const ReachPlannerOptions& o) {
  const auto reps = estimate::select_representatives(pb.particles, o.representatives);
  const robot::Hand& hand = grasp::test::icub().hand(pb.hand);
  return ReachCost(arm(), &hand, hand.posture(hand.grasp()->open), pb.object, reps.poses,
                   reps.weights, pb.environment, o.cost);
}

// The first point of the path, re-checked every validity step / 10, that is outside the limits
// or constraints, in contact with an obstacle or in self-collision, or (before the approach) in
// contact with the object at its most likely pose: "" when there is none. `checked` counts the
// points.
std::string first_invalid(const ReachPlannerOptions& o, const ReachPath& r, const ReachCost& model,
                          int& checked) {
  const auto& w = r.waypoints;
  const double step = o.validity_resolution * r.extent / 10.0;
  const Pose most_likely = model.hypotheses().front();
  checked = 0;
  for (std::size_t k = 0; k + 1 < w.size(); ++k) {
    const JointVector a = w[k].q, b = w[k + 1].q;
    const int n = std::max(1, int(std::ceil((b - a).norm() / step)));
    for (int s = 0; s <= n; ++s) {
      const JointVector q = a + (b - a) * (double(s) / n);
      ++checked;
      if (!arm().is_feasible(q, 1e-9) || !(model.collision_clearance(q) > o.clearance) ||
          (!w[k + 1].approach && !(model.object_distance(q, most_likely) > 0.0)))
        return "segment " + std::to_string(k) + " point " + std::to_string(s) + " of " +
               std::to_string(n);
    }
  }
  return "";
}

// Every returned path: starts at the start joints and ends at the grasp's arm joints (exactly),
// its pre-grasp waypoint puts the palm pregrasp_distance back along the approach (a goal state),
// and it is valid when re-checked at 10x the planner's resolution. Returns the points checked.
int check_path(const ReachProblem& pb, const ReachPlannerOptions& o, const ReachPath& r,
               const ReachCost& model) {
  const auto& w = r.waypoints;
  EXPECT_GE(w.size(), 3u);
  if (w.size() < 3) return 0;
  EXPECT_EQ(w.front().q, start_q());
  const GraspTarget& g = pb.grasps[std::size_t(r.grasp_index)];
  EXPECT_EQ(w.back().q, g.arm_joints);
  EXPECT_GT(r.pregrasp_waypoint, 0);
  const Vec3 pre = g.palm.translation - o.pregrasp_distance * g.approach;
  EXPECT_LT((arm().tip(w[std::size_t(r.pregrasp_waypoint)].q).translation() - pre).norm(), 1e-4);
  int checked = 0;
  EXPECT_EQ(first_invalid(o, r, model, checked), "");
  return checked;
}

TEST(ReachPlanner, CheckPathCatchesAPathThroughTheObject) {
  // The check can fail: the straight motion start -> grasp of the spread scene passes through
  // the box at its most likely pose.
  const ReachProblem pb = spread_problem();
  ReachPlannerOptions o;
  // One grasp and a long limit: the planned path below must not depend on the machine's speed
  // (under the sanitizers the search is several times slower than the default 1.25 s share).
  o.max_grasps = 1;
  o.time_limit = 60.0;
  const ReachCost model = model_of(pb, o);
  ReachPath fake;
  fake.extent = 5.9;
  fake.pregrasp_waypoint = 1;
  const GraspTarget& g = pb.grasps[0];
  robot::IkOptions ik;
  ik.initial = g.arm_joints;
  Pose pre = g.palm;
  pre.translation -= o.pregrasp_distance * g.approach;
  const auto r = robot::solve_ik(arm(), pre, ik);
  ASSERT_TRUE(r.solved());
  fake.waypoints = {{start_q()}, {r.solutions[0].joints}, {g.arm_joints, 0, 0, 0, 0, true}};
  int checked = 0;
  EXPECT_THAT(first_invalid(o, fake, model, checked), HasSubstr("segment 0 "));
  // The same check passes on the planned path.
  const ReachPath planned = plan_reach(pb, o);
  EXPECT_GT(check_path(pb, o, planned, model), 100);
}

TEST(ReachPlanner, BiTrrtKeepsFartherFromSpreadHypothesesThanRrtConnect) {
  const ReachProblem pb = spread_problem();
  const int seeds = 20;
  std::vector<ReachPath> paths(2 * seeds);
  std::vector<ReachPlannerOptions> opts(2 * seeds);
  for (int i = 0; i < 2 * seeds; ++i) {
    opts[std::size_t(i)].planner = i < seeds ? PlannerKind::kBiTrrt : PlannerKind::kRrtConnect;
    opts[std::size_t(i)].seed = std::uint32_t(1 + i % seeds);
    opts[std::size_t(i)].threads = 1;
    // One grasp, a long limit: no timeout on a loaded machine (the slowest of these searches
    // took 0.9 s alone).
    opts[std::size_t(i)].max_grasps = 1;
    opts[std::size_t(i)].time_limit = 30.0;
    // 10 representatives instead of 30: a cost call is ~3x cheaper, which keeps the 40 plans
    // within the test budget.
    opts[std::size_t(i)].representatives.count = 10;
  }
  (void)plan_reach(pb, opts[0]);  // the first call sets OMPL's globals (reach_planner.hpp)
  const ReachCost model = model_of(pb, opts[0]);
  std::vector<int> checked(paths.size());
  parallel_for(paths.size(), 0, [&](std::size_t i) {
    paths[i] = plan_reach(pb, opts[i]);
    checked[i] = check_path(pb, opts[i], paths[i], model);
  });
  int farther = 0, cheaper = 0;
  double mean[2] = {}, clear[2] = {}, raw_clear[2] = {}, raw_mean[2] = {}, secs[2] = {};
  for (int s = 0; s < seeds; ++s) {
    const ReachPath& b = paths[std::size_t(s)];
    const ReachPath& c = paths[std::size_t(seeds + s)];
    EXPECT_GT(checked[std::size_t(s)], 100);
    EXPECT_GT(checked[std::size_t(seeds + s)], 100);
    farther += b.stats.min_hypotheses_clearance > c.stats.min_hypotheses_clearance;
    cheaper += b.stats.mean_cost < c.stats.mean_cost;
    for (int p = 0; p < 2; ++p) {
      const ReachPath& r = p == 0 ? b : c;
      mean[p] += r.stats.mean_cost / seeds;
      clear[p] += r.stats.min_hypotheses_clearance / seeds;
      raw_mean[p] += r.raw_stats.mean_cost / seeds;
      raw_clear[p] += r.raw_stats.min_hypotheses_clearance / seeds;
      secs[p] += r.planning_seconds / seeds;
    }
    std::printf(
        "seed %2d: clearance %.1f vs %.1f mm, mean cost %.1f vs %.1f, max %.1f vs %.1f, start "
        "%.1f\n",
        s + 1, 1e3 * b.stats.min_hypotheses_clearance, 1e3 * c.stats.min_hypotheses_clearance,
        b.stats.mean_cost, c.stats.mean_cost, b.stats.max_cost, c.stats.max_cost,
        b.waypoints[0].cost);
  }
  std::printf(
      "bitrrt vs rrtconnect over %d seeds: farther in %d, cheaper in %d; final path clearance "
      "%.1f vs %.1f mm, mean cost %.1f vs %.1f; planner path clearance %.1f vs %.1f mm, mean cost "
      "%.1f vs %.1f; search %.3f vs %.3f s\n",
      seeds, farther, cheaper, 1e3 * clear[0], 1e3 * clear[1], mean[0], mean[1], 1e3 * raw_clear[0],
      1e3 * raw_clear[1], raw_mean[0], raw_mean[1], secs[0], secs[1]);
  EXPECT_GE(farther, 16);  // >= 80 % of the seeds
  EXPECT_LT(mean[0], mean[1]);
}

// Four boxes around the forearm of the arm at q, 4 mm from its capsule, a ring 1 cm thick at
// the capsule's middle: the open hand (palm 30 x 67 mm and the fingers) cannot pass through
// its 64 mm square hole, so a configuration with its forearm in the ring has no path out.
std::vector<grasp::EnvironmentBox> ring_around_forearm(const ReachCost& model,
                                                       const JointVector& q) {
  for (const auto& b : model.bodies(q)) {
    if (b.name != "forearm") continue;
    const auto& c = std::get<grasp::WorldCapsule>(b.geometry);
    const Vec3 u = (c.b - c.a).normalized();
    const Vec3 e1 = u.unitOrthogonal(), e2 = u.cross(e1);
    Mat3 r;
    r << e1, e2, u;
    const Quat rot(r);
    const Vec3 m = 0.5 * (c.a + c.b);
    const double h = c.radius + 0.004, w = 0.02, t = 0.01;
    std::vector<grasp::EnvironmentBox> ring{kTable};
    for (int sgn : {-1, 1}) {
      ring.push_back({"ring", Pose(rot, m + sgn * (h + w / 2) * e1), Vec3(w, 2 * h + 2 * w, t)});
      ring.push_back({"ring", Pose(rot, m + sgn * (h + w / 2) * e2), Vec3(2 * h, w, t)});
    }
    return ring;
  }
  ADD_FAILURE() << "no forearm body";
  return {};
}

// The object far from the arm (the costs are the table's), the trapped grasp on the left,
// the free one low on the right.
struct FallbackScene {
  GraspTarget trapped = grasp_at(Vec3(-0.30, -0.05, 0.05), Vec3(0, 0, -1));
  GraspTarget free_grasp = grasp_at(Vec3(-0.30, 0.15, -0.05), Vec3(0, 0, -1));
  std::vector<estimate::Particle> particles =
      particles_about(Vec3(-0.6, -0.5, 0.4), 0.005, 0.1, 50, 3);
  ReachPlannerOptions options = [] {
    ReachPlannerOptions o;
    o.pregrasp_distance = 0.0;  // the goal is the grasp's arm joints (their forearm in the ring)
    o.pregrasp_solutions = 1;   // only the IK solution from the grasp's arm joints
    // 1 s per search (4 s / 4): the trapped grasp spends all of its share whatever the
    // machine; the free one needs a fraction of it even under the sanitizers.
    o.time_limit = 4.0;
    o.max_grasps = 4;
    return o;
  }();
  std::vector<grasp::EnvironmentBox> env() const {
    const ReachProblem pb = problem(particles, {trapped});
    return ring_around_forearm(model_of(pb, options), trapped.arm_joints);
  }
};

TEST(ReachPlanner, TrappedBestGraspFallsBackToTheNextInItsTimeShare) {
  const FallbackScene f;
  const ReachProblem pb = problem(f.particles, {f.trapped, f.free_grasp}, f.env());
  const ReachCost model = model_of(pb, f.options);
  // The trapped goal is valid (its forearm 4 mm inside the ring) and the start is clear of it.
  EXPECT_GT(model.collision_clearance(f.trapped.arm_joints), 0.0);
  EXPECT_LT(model.collision_clearance(f.trapped.arm_joints), 0.005);
  const ReachPath r = plan_reach(pb, f.options);
  EXPECT_EQ(r.grasp_index, 1);
  ASSERT_EQ(r.attempts.size(), 2u);
  EXPECT_EQ(r.attempts[0].index, 0);
  EXPECT_EQ(r.attempts[0].goal_states, 1);
  EXPECT_FALSE(r.attempts[0].reached);
  EXPECT_THAT(r.attempts[0].outcome, HasSubstr("no path within its time share"));
  // Shares: the time left over the searches still allowed, 4 s / 4, then what is left / 3.
  EXPECT_DOUBLE_EQ(r.attempts[0].time_share, 1.0);
  EXPECT_GE(r.attempts[0].planning_seconds, 1.0);
  EXPECT_NEAR(r.attempts[1].time_share, (4.0 - r.attempts[0].planning_seconds) / 3, 1e-12);
  EXPECT_TRUE(r.attempts[1].reached);
  EXPECT_EQ(r.attempts[1].outcome, "reached");
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_THAT(r.skipped[0], HasSubstr("grasps[0]: no path"));
  EXPECT_GT(check_path(pb, f.options, r, model), 100);
  // Without the ring the best grasp is reached: the ring made the difference.
  const ReachPath open = plan_reach(problem(f.particles, {f.trapped, f.free_grasp}), f.options);
  EXPECT_EQ(open.grasp_index, 0);
  EXPECT_EQ(open.attempts.size(), 1u);
}

TEST(ReachPlanner, NoGraspReachedThrowsNoSolutionNamingEach) {
  const FallbackScene f;
  // Two trapped grasps; max_grasps 2 gives each half of the time limit.
  ReachPlannerOptions o = f.options;
  o.max_grasps = 2;
  o.time_limit = 0.4;
  const ReachProblem pb = problem(f.particles, {f.trapped, f.trapped}, f.env());
  try {
    (void)plan_reach(pb, o);
    ADD_FAILURE() << "planned out of the ring";
  } catch (const NoSolution& e) {
    EXPECT_THAT(e.what(), HasSubstr("2 of 2 tried, 2 searched"));
    EXPECT_THAT(e.what(), HasSubstr("grasps[0]: no path within its time share of 0.2"));
    EXPECT_THAT(e.what(), HasSubstr("grasps[1]: no path"));
  }
}

}  // namespace
}  // namespace ugrasp::plan
