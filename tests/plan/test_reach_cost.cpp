// The reach cost of Eq. (10) against a brute-force FCL computation (every robot body against
// every hypothesis and obstacle, no broad phase, no closed forms), its monotonicity as the hand
// moves toward a hypothesis, the state-validity clearance and the cost's time per call.
#include <fcl/fcl.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "grasp/grasp_test_util.hpp"
#include "plan/plan_test_util.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/io/mesh_file.hpp"
#include "ugrasp/plan/reach_cost.hpp"
#include "ugrasp/robot/ik.hpp"
#include "ugrasp/shape/fcl_geometry.hpp"

namespace ugrasp::plan {
namespace {

using grasp::test::icub;
using robot::JointVector;

using test::arm;
const robot::Hand& hand() { return icub().hand("right_hand"); }
JointVector open_motors() { return hand().posture(hand().grasp()->open); }

// The bundled scene's table and a shelf above it, the box at the scene's truth.
std::vector<grasp::EnvironmentBox> environment() {
  return {{"table", Pose(Quat::Identity(), Vec3(-0.45, 0.0, -0.165)), Vec3(0.6, 1.2, 0.03)},
          {"shelf", Pose(Quat::Identity(), Vec3(-0.35, 0.25, 0.05)), Vec3(0.2, 0.1, 0.02)}};
}
const Vec3 kTruth(-0.30, 0.10, -0.1075);

// n hypotheses spread by ~2 cm and ~10° about the truth, with uneven weights.
void hypotheses(int n, std::uint64_t seed, std::vector<Pose>& poses, std::vector<double>& w) {
  Rng rng(seed);
  poses.clear();
  w.clear();
  for (int i = 0; i < n; ++i) {
    const Vec3 t = kTruth + 0.02 * Vec3(rng.normal(), rng.normal(), 0.3 * rng.normal());
    const Vec3 r = 0.17 * Vec3(0.2 * rng.normal(), 0.2 * rng.normal(), rng.normal());
    poses.emplace_back(Quat(Eigen::AngleAxisd(r.norm(), r.normalized())), t);
    w.push_back(0.1 + rng.uniform());
  }
}

// Brute force: FCL distance of every body (its own FCL primitive) to `geom` at `tf`.
double brute_distance(const std::vector<grasp::Body>& bodies, const fcl::CollisionGeometryd* geom,
                      const fcl::Transform3d& tf) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& b : bodies) {
    std::shared_ptr<fcl::CollisionGeometryd> g;
    fcl::Transform3d t = fcl::Transform3d::Identity();
    if (const auto* c = std::get_if<grasp::WorldCapsule>(&b.geometry)) {
      const Vec3 axis = c->b - c->a;
      if (axis.norm() < 1e-12) {
        g = std::make_shared<fcl::Sphered>(c->radius);
      } else {
        g = std::make_shared<fcl::Capsuled>(c->radius, axis.norm());
        t.linear() = Quat::FromTwoVectors(Vec3::UnitZ(), axis.normalized()).toRotationMatrix();
      }
      t.translation() = 0.5 * (c->a + c->b);
    } else {
      const auto& box = std::get<grasp::WorldBox>(b.geometry);
      g = std::make_shared<fcl::Boxd>(box.size.x(), box.size.y(), box.size.z());
      t = box.pose.isometry();
    }
    fcl::DistanceRequestd req;
    req.gjk_solver_type = fcl::GST_INDEP;
    req.distance_tolerance = 1e-10;
    fcl::DistanceResultd res;
    fcl::distance(geom, tf, g.get(), t, req, res);
    best = std::min(best, res.min_distance);
  }
  return best;
}

double brute_cost(const ReachCost& cost, const AnyShape& shape, const JointVector& q) {
  const auto bodies = cost.bodies(q);
  const double dmin = cost.options().min_distance;
  const FclGeometry obj = fcl_geometry(shape, MeshCollisionModel::kConvexHull);
  double object_term = 0.0;
  for (std::size_t i = 0; i < cost.hypotheses().size(); ++i)
    object_term +=
        cost.weights()[i] /
        std::max(brute_distance(bodies, obj.get(), cost.hypotheses()[i].isometry()), dmin);
  double obstacle_term = 0.0;
  for (const auto& e : cost.environment()) {
    const fcl::Boxd box(e.size.x(), e.size.y(), e.size.z());
    obstacle_term = std::max(obstacle_term,
                             1.0 / std::max(brute_distance(bodies, &box, e.pose.isometry()), dmin));
  }
  return std::max(obstacle_term, object_term);
}

// Random feasible arm configurations, reproducible.
std::vector<JointVector> random_configurations(int n, std::uint64_t seed) {
  const robot::IkSolver ik(arm());
  Rng rng(seed);
  std::vector<JointVector> out;
  for (int i = 0; i < n; ++i) out.push_back(ik.random_feasible(rng));
  return out;
}

class ReachCostShapes : public ::testing::TestWithParam<int> {};

TEST_P(ReachCostShapes, MatchesBruteForceFcl) {
  const AnyShape shapes[] = {grasp::test::paper_box(), Cylinder(0.011, 0.09), Sphere(0.035)};
  const AnyShape& shape = shapes[GetParam()];
  std::vector<Pose> poses;
  std::vector<double> w;
  hypotheses(30, 7, poses, w);
  const ReachCost cost(arm(), &hand(), open_motors(), shape, poses, w, environment());
  int near = 0, compared = 0;
  for (const auto& q : random_configurations(300, 11)) {
    const CostTerms t = cost.terms(q);
    const double brute = brute_cost(cost, shape, q);
    EXPECT_NEAR(t.cost, brute, 1e-6 * brute) << "q = " << q.transpose();
    EXPECT_EQ(t.cost, cost.cost(q));
    EXPECT_EQ(t.cost, std::max(t.obstacle_term, t.object_term));
    if (t.nearest_hypothesis_distance < 0.1) ++near;
    ++compared;
  }
  EXPECT_EQ(compared, 300);
  EXPECT_GT(near, 5);  // some configurations come close to the object: the exact part is tested
}

INSTANTIATE_TEST_SUITE_P(BoxCylinderSphere, ReachCostShapes, ::testing::Values(0, 1, 2));

TEST(ReachCost, MeshUsesItsConvexHullAndMatchesBruteForce) {
  // The horse (not convex): the cost's distances are to its convex hull (a lower bound).
  const TriangleMesh mesh =
      io::read_triangle_mesh(std::string(UGRASP_DATA_DIR) + "/objects/horse.obj");
  std::vector<Pose> poses;
  std::vector<double> w;
  hypotheses(10, 3, poses, w);
  const ReachCost cost(arm(), &hand(), open_motors(), mesh, poses, w, environment());
  for (const auto& q : random_configurations(60, 5)) {
    const double brute = brute_cost(cost, mesh, q);
    EXPECT_NEAR(cost.cost(q), brute, 1e-6 * brute);
    // Hull distance <= surface distance (FCL's triangle model, away from contact).
    const FclGeometry tri = fcl_geometry(mesh, MeshCollisionModel::kTriangles);
    const double d_tri = brute_distance(cost.bodies(q), tri.get(), poses[0].isometry());
    if (d_tri > 1e-3) {
      EXPECT_LE(cost.object_distance(q, poses[0]), d_tri + 1e-6);
    }
  }
}

TEST(ReachCost, IsTheWeightedSumOfInverseDistancesAndTheObstacleMaximum) {
  std::vector<Pose> poses;
  std::vector<double> w;
  hypotheses(5, 9, poses, w);
  const ReachCost cost(arm(), &hand(), open_motors(), grasp::test::paper_box(), poses, w,
                       environment());
  double wsum = 0.0;
  for (double x : w) wsum += x;
  for (const auto& q : random_configurations(50, 13)) {
    const CostTerms t = cost.terms(q);
    double object_term = 0.0;
    for (std::size_t i = 0; i < poses.size(); ++i)
      object_term += (w[i] / wsum) / std::max(cost.object_distance(q, poses[i]), 1e-3);
    EXPECT_NEAR(t.object_term, object_term, 1e-12 * object_term);
    const double d = std::min(cost.obstacle_distance(q, 0), cost.obstacle_distance(q, 1));
    EXPECT_EQ(t.obstacle_distance, d);
    EXPECT_NEAR(t.obstacle_term, 1.0 / std::max(d, 1e-3), 1e-12 * t.obstacle_term);
    EXPECT_EQ(t.first_hypothesis_distance, cost.object_distance(q, poses[0]));
    EXPECT_LE(t.cost, 1000.0 + 1e-9);  // 1 / min_distance
  }
}

// The palm moves straight toward the box (IK with continuation): the object term rises at every
// step, and reversing the sequence would fail the check.
TEST(ReachCost, RisesAsTheHandMovesTowardAHypothesis) {
  // The box 30 cm in front of the palm at the middle of the joint box, along the palm normal.
  const JointVector q0 = arm().middle();
  const Pose palm0 = arm().tip_pose(q0);
  const Vec3 approach = palm0.rotation * hand().grasp()->approach;
  const Vec3 centre = palm0.translation + 0.3 * approach;
  const std::vector<Pose> poses{Pose(Quat::Identity(), centre)};
  const ReachCost cost(arm(), &hand(), open_motors(), grasp::test::paper_box(), poses, {1.0}, {});
  Pose palm = palm0;
  robot::IkOptions ik;
  ik.solutions = 1;
  ik.initial = q0;
  std::vector<double> terms, distances;
  for (double back = 0.3; back >= 0.13 - 1e-12; back -= 0.01) {
    palm.translation = centre - back * approach;
    const auto r = robot::solve_ik(arm(), palm, ik);
    ASSERT_TRUE(r.solved()) << back;
    ik.initial = r.solutions[0].joints;
    const CostTerms t = cost.terms(r.solutions[0].joints);
    terms.push_back(t.object_term);
    distances.push_back(t.first_hypothesis_distance);
  }
  ASSERT_GT(terms.size(), 15u);
  for (std::size_t k = 1; k < terms.size(); ++k) {
    EXPECT_GT(terms[k], terms[k - 1]) << k;
    EXPECT_LT(distances[k], distances[k - 1]) << k;
  }
  EXPECT_GT(terms.back(), 2.0 * terms.front());
  const std::vector<double> reversed(terms.rbegin(), terms.rend());
  EXPECT_FALSE(std::is_sorted(reversed.begin(), reversed.end()));  // the check can fail
}

TEST(ReachCost, ClearanceMatchesBruteForceOverObstaclesAndSelfPairs) {
  std::vector<Pose> poses;
  std::vector<double> w;
  hypotheses(3, 1, poses, w);
  const ReachCost cost(arm(), &hand(), open_motors(), grasp::test::paper_box(), poses, w,
                       environment());
  // iCub: abdomen, chest, shoulder, upper_arm, forearm, then the palm and 16 finger capsules.
  const auto bodies0 = cost.bodies(arm().middle());
  ASSERT_EQ(bodies0.size(), 5u + 1u + 16u);
  int torso_forearm = 0, upper_hand = 0;
  for (const auto& [i, j] : cost.self_collision_pairs()) {
    const std::string a = bodies0[std::size_t(i)].name, b = bodies0[std::size_t(j)].name;
    EXPECT_NE(a + b, "upper_armforearm");
    EXPECT_NE(a + b, "chestupper_arm");
    if ((a == "abdomen" || a == "chest") && b == "forearm") ++torso_forearm;
    if (a == "upper_arm" && j >= 5) ++upper_hand;
  }
  EXPECT_EQ(torso_forearm, 2);
  EXPECT_EQ(upper_hand, 17);
  int colliding = 0, self_colliding = 0;
  for (const auto& q : random_configurations(2000, 17)) {
    const auto bodies = cost.bodies(q);
    double brute = std::numeric_limits<double>::infinity();
    for (const auto& e : cost.environment())
      brute = std::min(brute, [&] {
        double d = std::numeric_limits<double>::infinity();
        const grasp::Body box{e.name, -1, 0, grasp::WorldBox{e.pose, e.size}};
        for (const auto& b : bodies) d = std::min(d, grasp::body_distance(b, box));
        return d;
      }());
    double self = std::numeric_limits<double>::infinity();
    for (const auto& [i, j] : cost.self_collision_pairs())
      self = std::min(self, grasp::body_distance(bodies[std::size_t(i)], bodies[std::size_t(j)]));
    const double c = cost.collision_clearance(q);
    const double expected = std::min(brute, self);
    if (expected > 1e-9) {
      EXPECT_NEAR(c, expected, 1e-7) << q.transpose();
    } else {
      EXPECT_LE(c, 1e-7);  // in contact: both report it (depths may differ)
      ++colliding;
      if (self <= 1e-9) ++self_colliding;
    }
  }
  // Both outcomes occur, and self-collisions among them: the checks can fail.
  EXPECT_GT(colliding, 10);
  EXPECT_GT(self_colliding, 2);
  EXPECT_LT(colliding, 1900);
  std::printf("%d of 2000 in contact, %d self\n", colliding, self_colliding);
}

TEST(ReachCost, RejectsBadHypotheses) {
  const AnyShape box = grasp::test::paper_box();
  EXPECT_THROW(ReachCost(arm(), &hand(), open_motors(), box, {}, {}, {}), InputError);
  EXPECT_THROW(ReachCost(arm(), &hand(), open_motors(), box, {Pose{}}, {0.0}, {}), InputError);
  EXPECT_THROW(ReachCost(arm(), &hand(), open_motors(), box, {Pose{}}, {1.0, 2.0}, {}), InputError);
  ReachCostOptions o;
  o.min_distance = 0.0;
  EXPECT_THROW(ReachCost(arm(), &hand(), open_motors(), box, {Pose{}}, {1.0}, {}, o), InputError);
}

TEST(ReachCost, TimePerCall) {
  std::vector<Pose> poses;
  std::vector<double> w;
  hypotheses(30, 7, poses, w);
  const ReachCost cost(arm(), &hand(), open_motors(), grasp::test::paper_box(), poses, w,
                       environment());
  const auto qs = random_configurations(2000, 23);
  double sink = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& q : qs) sink += cost.cost(q);
  const double us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() /
      double(qs.size());
  RecordProperty("microseconds_per_cost_call", std::to_string(us));
  std::printf("reach cost: %.2f us per call (30 hypotheses, 2 obstacles, 22 bodies)\n", us);
  EXPECT_GT(sink, 0.0);
  EXPECT_EQ(cost.calls(), qs.size());
  EXPECT_LT(us, 2000.0);  // generous: sanitizer builds are ~10x slower
}

}  // namespace
}  // namespace ugrasp::plan
