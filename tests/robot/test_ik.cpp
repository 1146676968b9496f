// Inverse kinematics on poses made by FK from random feasible joints (the acceptance
// test), distinct solutions, determinism, limits and constraints, and unreachable targets.
#include <gtest/gtest.h>

#include "robot_test_util.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/robot/ik.hpp"

namespace ugrasp::robot {
namespace {

using test::degrees;
using test::icub;
using test::kDeg;

struct Stats {
  int poses = 0, solved = 0;
  double worst_position = 0, worst_orientation = 0;
};

// Poses from FK of random joint vectors inside the box and the file's constraints.
Stats run_random_poses(const KinematicChain& chain, int poses, std::uint64_t seed) {
  const IkSolver solver(chain);
  const Rng rng(seed);
  Stats s;
  for (int i = 0; i < poses; ++i) {
    Rng r = rng.stream(static_cast<std::uint64_t>(i));
    const JointVector q = solver.random_feasible(r);
    EXPECT_TRUE(chain.is_feasible(q, 0.0));
    const Pose target = chain.tip_pose(q);
    const IkResult res = solver.solve(target);
    ++s.poses;
    if (!res.solved()) continue;
    ++s.solved;
    EXPECT_EQ(res.status, IkStatus::kSolved);
    for (const IkSolution& sol : res.solutions) {
      // Every returned joint within limits (the box exactly, the linear rows to 1e-9 rad).
      for (int j = 0; j < chain.num_joints(); ++j) {
        EXPECT_GE(sol.joints[j], chain.lower()[j]);
        EXPECT_LE(sol.joints[j], chain.upper()[j]);
      }
      EXPECT_LE(chain.constraint_violation(sol.joints), 1e-9);
      // The reported residuals are the true ones.
      const Pose got = chain.tip_pose(sol.joints);
      const double pe = (got.translation - target.translation).norm();
      const double oe = rotation_angle(got.rotation, target.rotation);
      EXPECT_NEAR(pe, sol.position_error, 1e-12);
      EXPECT_NEAR(oe, sol.orientation_error, 1e-7);
      s.worst_position = std::max(s.worst_position, pe);
      s.worst_orientation = std::max(s.worst_orientation, oe);
    }
  }
  return s;
}

TEST(Ik, RightArmThousandRandomPoses) {
  const Stats s = run_random_poses(icub().chain("right_arm"), 1000, 20240601);
  EXPECT_GE(s.solved, 990) << "success " << s.solved << " / " << s.poses;
  EXPECT_LE(s.worst_position, 1e-3);
  EXPECT_LE(s.worst_orientation, 1.0 * kDeg);
  // The solver's own tolerances are far tighter than the 1 mm / 1 deg requirement.
  EXPECT_LE(s.worst_position, IkOptions{}.position_tolerance);
  EXPECT_LE(s.worst_orientation, IkOptions{}.orientation_tolerance);
}

TEST(Ik, LeftArmThousandRandomPoses) {
  const Stats s = run_random_poses(icub().chain("left_arm"), 1000, 777001);
  EXPECT_GE(s.solved, 990) << "success " << s.solved << " / " << s.poses;
  EXPECT_LE(s.worst_position, 1e-3);
  EXPECT_LE(s.worst_orientation, 1.0 * kDeg);
}

// "Within limits" read as the joint box alone: uniform box samples of the arm violate the iCub's
// extra shoulder/forearm constraints 58 % of the time, and a constrained arm cannot always reach
// the pose such a posture makes. Without the constraints every box posture is admissible, and
// the same >= 99 % / 1 mm / 1 deg requirement holds on 1000 of them.
TEST(Ik, BoxUniformJointsOnTheArmWithoutExtraConstraints) {
  const auto& full = icub().chain("right_arm");
  const KinematicChain bare(full.name() + "_bare", full.base(), full.joints(), full.links(),
                            full.tool());
  const IkSolver solver(bare);
  Rng rng(61);
  int solved = 0;
  double worst_position = 0, worst_orientation = 0;
  for (int k = 0; k < 1000; ++k) {
    JointVector q(10);
    for (int j = 0; j < 10; ++j) q[j] = rng.uniform(bare.lower()[j], bare.upper()[j]);
    const Pose target = bare.tip_pose(q);
    const IkResult res = solver.solve(target);
    if (!res.solved()) continue;
    ++solved;
    const Pose got = bare.tip_pose(res.solutions[0].joints);
    EXPECT_TRUE(bare.is_feasible(res.solutions[0].joints, 0.0));
    worst_position = std::max(worst_position, (got.translation - target.translation).norm());
    worst_orientation = std::max(worst_orientation, rotation_angle(got.rotation, target.rotation));
  }
  EXPECT_GE(solved, 990);
  EXPECT_LE(worst_position, 1e-3);
  EXPECT_LE(worst_orientation, 1.0 * kDeg);
}

TEST(Ik, V1ArmAndEyeChains) {
  const Stats v1 = run_random_poses(icub().chain("right_arm_v1"), 300, 99);
  EXPECT_GE(v1.solved, 297);
  // Eye chains: 9 robot joints drive 8 links (pan = version -+ vergence/2); a full 6D camera
  // pose is still reachable when it came from FK.
  const Stats eye = run_random_poses(icub().chain("left_eye"), 300, 98);
  EXPECT_GE(eye.solved, 297);
  EXPECT_LE(eye.worst_position, 1e-3);
}

TEST(Ik, SeveralDistinctSolutionsForOnePose) {
  const auto& chain = icub().chain("right_arm");
  const Pose target = chain.tip_pose(degrees({10, 0, 0, -30, 30, 0, 45, 0, 0, 0}));
  IkOptions o;
  o.solutions = 6;
  o.seed = 3;
  const IkResult res = IkSolver(chain, o).solve(target);
  ASSERT_TRUE(res.solved());
  ASSERT_EQ(res.solutions.size(), 6u);
  for (std::size_t a = 0; a < res.solutions.size(); ++a) {
    EXPECT_LE(res.solutions[a].position_error, o.position_tolerance);
    EXPECT_LE(res.solutions[a].orientation_error, o.orientation_tolerance);
    EXPECT_TRUE(chain.is_feasible(res.solutions[a].joints));
    for (std::size_t b = 0; b < a; ++b)
      EXPECT_GE((res.solutions[a].joints - res.solutions[b].joints).norm(), o.distinct_distance);
  }
  EXPECT_GE(res.attempts, 6);
  EXPECT_LE(res.attempts, o.max_attempts);
}

TEST(Ik, DeterministicForASeed) {
  const auto& chain = icub().chain("right_arm");
  const Pose target = chain.tip_pose(degrees({0, 5, -10, -50, 40, 20, 60, 10, -20, 5}));
  IkOptions o;
  o.solutions = 4;
  o.seed = 12;
  const IkResult a = IkSolver(chain, o).solve(target);
  const IkResult b = IkSolver(chain, o).solve(target);
  ASSERT_EQ(a.solutions.size(), b.solutions.size());
  for (std::size_t i = 0; i < a.solutions.size(); ++i)
    EXPECT_EQ(a.solutions[i].joints, b.solutions[i].joints);  // bit for bit
  EXPECT_EQ(a.iterations, b.iterations);
  o.seed = 13;
  const IkResult c = IkSolver(chain, o).solve(target);
  ASSERT_GE(c.solutions.size(), 2u);
  // Start 0 is the same for every seed; the random restarts differ.
  EXPECT_EQ(c.solutions[0].joints, a.solutions[0].joints);
  EXPECT_GT((c.solutions[1].joints - a.solutions[1].joints).norm(), 1e-6);
}

TEST(Ik, InitialGuessAtTheSolutionReturnsIt) {
  const auto& chain = icub().chain("right_arm");
  const JointVector q = degrees({3, -2, 8, -40, 35, 15, 70, -5, -10, 3});
  IkOptions o;
  o.initial = q;
  const IkResult res = IkSolver(chain, o).solve(chain.tip_pose(q));
  ASSERT_TRUE(res.solved());
  EXPECT_EQ(res.iterations, 0);
  EXPECT_LT((res.solutions[0].joints - q).norm(), 1e-12);
}

TEST(Ik, FarTargetsAreUnreachableWithoutIterating) {
  const auto& chain = icub().chain("right_arm");
  EXPECT_NEAR(chain.max_reach(), 0.6674, 1e-4);
  Rng rng(17);
  for (int k = 0; k < 50; ++k) {
    // 1 m from the shoulder in a random direction, random orientation.
    const Vec3 shoulder(-0.0108, 0.110, 0.1753);
    const Pose target(rng.rotation(), shoulder + 1.0 * rng.unit_vector());
    const IkResult res = solve_ik(chain, target);
    EXPECT_EQ(res.status, IkStatus::kBeyondReach);
    EXPECT_TRUE(res.solutions.empty());
    EXPECT_EQ(res.iterations, 0);
    EXPECT_EQ(res.attempts, 0);
  }
}

// "Poses 1 m away" read as 1 m from where the palm can be: most such targets are beyond the
// reach bound (rejected before any iteration), the rest fail within the bounded starts.
TEST(Ik, OneMetreFromReachablePalmPosesIsUnreachable) {
  const auto& chain = icub().chain("right_arm");
  const IkSolver solver(chain);
  Rng rng(71);
  int beyond = 0, not_converged = 0;
  for (int k = 0; k < 200; ++k) {
    Rng r = rng.stream(static_cast<std::uint64_t>(k));
    const Pose palm = chain.tip_pose(solver.random_feasible(r));
    const Pose target(palm.rotation, palm.translation + 1.0 * rng.unit_vector());
    const IkResult res = solver.solve(target);
    EXPECT_FALSE(res.solved());
    EXPECT_LE(res.attempts, solver.options().max_attempts);
    EXPECT_LE(res.iterations, solver.options().max_attempts * solver.options().max_iterations);
    if (res.status == IkStatus::kBeyondReach) {
      ++beyond;
      EXPECT_EQ(res.iterations, 0);
    } else if (res.status == IkStatus::kNotConverged) {
      ++not_converged;
    }
  }
  EXPECT_EQ(beyond + not_converged, 200);
  EXPECT_GT(beyond, 150);  // 474 of 500 with another seed
}

TEST(Ik, UnreachableInsideTheReachSphereIsBounded) {
  // Behind the robot's back, below the waist: within max_reach of the base, but no arm posture
  // gets there. Every start runs and fails; the work is bounded by the options.
  const auto& chain = icub().chain("right_arm");
  const Pose target(Quat::Identity(), Vec3(0.25, 0.0, -0.25));
  ASSERT_LT((target.translation - chain.reach_center()).norm(), chain.max_reach());
  IkOptions o;
  const IkResult res = IkSolver(chain, o).solve(target);
  EXPECT_EQ(res.status, IkStatus::kNotConverged);
  EXPECT_TRUE(res.solutions.empty());
  EXPECT_EQ(res.attempts, o.max_attempts);
  EXPECT_LE(res.iterations, o.max_attempts * o.max_iterations);
}

TEST(Ik, ConstraintsFromTheFileAreHonoured) {
  // The same arm without the extra constraints reaches poses the constrained arm must reach
  // differently (or not at all): e.g. with the shoulder abducted to 130 deg (> 100).
  const auto& full = icub().chain("right_arm");
  const KinematicChain bare(full.name() + "_bare", full.base(), full.joints(), full.links(),
                            full.tool());
  EXPECT_TRUE(bare.all_constraints().empty());
  Rng rng(23);
  int violating_targets = 0, bare_violations = 0;
  for (int k = 0; k < 200; ++k) {
    JointVector q(10);
    for (int j = 0; j < 10; ++j) q[j] = rng.uniform(full.lower()[j], full.upper()[j]);
    if (full.constraint_violation(q) <= 0) continue;
    ++violating_targets;
    const Pose target = full.tip_pose(q);
    IkOptions o;
    o.initial = q;  // start at the constraint-violating answer
    const IkResult with = IkSolver(full, o).solve(target);
    for (const auto& s : with.solutions) EXPECT_LE(full.constraint_violation(s.joints), 1e-9);
    const IkResult without = IkSolver(bare, o).solve(target);
    ASSERT_TRUE(without.solved());
    if (full.constraint_violation(without.solutions[0].joints) > 1e-6) ++bare_violations;
  }
  EXPECT_GT(violating_targets, 50);
  // Unconstrained, the solver keeps the violating start (0 iterations); constrained, never.
  EXPECT_EQ(bare_violations, violating_targets);
}

TEST(Ik, RejectsBadOptions) {
  const auto& chain = icub().chain("right_arm");
  IkOptions o;
  o.solutions = 0;
  EXPECT_THROW(IkSolver(chain, o).solve(Pose()), std::invalid_argument);
  o = IkOptions{};
  o.initial = JointVector::Zero(3);
  EXPECT_THROW(IkSolver(chain, o).solve(chain.tip_pose(chain.middle())), std::invalid_argument);
}

}  // namespace
}  // namespace ugrasp::robot
