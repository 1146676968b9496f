// The simulation's fast paths against references: the closed-form capsule-box distance against
// dense sampling, and SimulationOptions::broad_phase against the reference path (every query
// made) on random hand and object poses.
#include <gtest/gtest.h>

#include <random>

#include "../../src/grasp/segment_math.hpp"
#include "grasp_test_util.hpp"

namespace ugrasp::grasp {
namespace {

using test::right_hand;

Vec3 uniform_in(std::mt19937_64& rng, double half) {
  std::uniform_real_distribution<double> u(-half, half);
  return Vec3(u(rng), u(rng), u(rng));
}

// Distance of the segment to the box by sampling t densely: an upper bound, within the slope
// (at most 1) times half the sample spacing of the segment length of the true minimum.
double sampled_segment_box(const Vec3& a, const Vec3& b, const Vec3& h, int samples) {
  double best = 1e300;
  for (int i = 0; i <= samples; ++i) {
    const Vec3 p = a + (double(i) / samples) * (b - a);
    best = std::min(best, (p.cwiseAbs() - h).cwiseMax(0.0).norm());
  }
  return best;
}

TEST(FastPath, SegmentBoxDistanceMatchesDenseSampling) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> side(0.005, 0.05);
  constexpr int kSamples = 20000;
  int inside = 0, outside = 0;
  double worst = 0.0;
  for (int n = 0; n < 2000; ++n) {
    const Vec3 h(side(rng), side(rng), side(rng));
    const Vec3 a = uniform_in(rng, 0.08), b = a + uniform_in(rng, 0.04);
    const auto exact = detail::segment_box_distance(a, b, h);
    const double sampled = sampled_segment_box(a, b, h, kSamples);
    const double spacing = (b - a).norm() / kSamples;
    ASSERT_LE(exact.distance, sampled + 1e-15) << n;
    ASSERT_GE(exact.distance, sampled - 0.5 * spacing - 1e-15) << n;
    worst = std::max(worst, sampled - exact.distance);
    // The reported t attains the distance.
    const Vec3 p = a + exact.t * (b - a);
    EXPECT_NEAR((p.cwiseAbs() - h).cwiseMax(0.0).norm(), exact.distance, 1e-15) << n;
    (exact.distance == 0.0 ? inside : outside) += 1;
  }
  EXPECT_GT(inside, 100);
  EXPECT_GT(outside, 1000);
  EXPECT_LT(worst, 1e-6);
  // The check can fail: a box 0.1 mm larger is another distance for the segments that miss it.
  const Vec3 h(0.02, 0.01, 0.03), a(0.05, 0.04, -0.01), b(0.03, 0.05, 0.02);
  const double d = detail::segment_box_distance(a, b, h).distance;
  EXPECT_GT(d, 0.01);
  EXPECT_GT(std::abs(detail::segment_box_distance(a, b, h + Vec3::Constant(1e-4)).distance - d),
            5e-5);
  // A degenerate segment is a point.
  EXPECT_NEAR(detail::segment_box_distance(a, a, h).distance,
              (a.cwiseAbs() - h).cwiseMax(0.0).norm(), 1e-15);
}

// Whether two outcomes agree in everything simulate() reports.
::testing::AssertionResult same_outcome(const GraspOutcome& x, const GraspOutcome& y) {
  if (x.success != y.success || x.failed != y.failed)
    return ::testing::AssertionFailure() << to_string(x.failed) << " vs " << to_string(y.failed);
  if (x.finger_s != y.finger_s || x.finger_stop != y.finger_stop || x.motors != y.motors)
    return ::testing::AssertionFailure() << "finger stops differ";
  if (x.penetration_depth != y.penetration_depth || x.penetrating_body != y.penetrating_body)
    return ::testing::AssertionFailure() << "penetration differs";
  if (x.contacts.size() != y.contacts.size())
    return ::testing::AssertionFailure()
           << x.contacts.size() << " vs " << y.contacts.size() << " contacts";
  for (std::size_t i = 0; i < x.contacts.size(); ++i)
    if (x.contacts[i].point != y.contacts[i].point || x.contacts[i].s != y.contacts[i].s ||
        x.contacts[i].body != y.contacts[i].body)
      return ::testing::AssertionFailure() << "contact " << i << " differs";
  if (x.force_closure.epsilon != y.force_closure.epsilon)
    return ::testing::AssertionFailure() << "epsilon differs";
  return ::testing::AssertionSuccess();
}

// Random pairs: the object at a random orientation above a table, the hand at one of the
// sampled candidates for that pose, perturbed (up to 0.3 rad, 2.5 cm), one in eight sent 6-20 cm
// away; outcomes of the fast and reference paths compared field by field.
void compare_paths(const AnyShape& shape, int pairs, std::uint64_t seed, bool expect_success) {
  const EnvironmentBox table{"table", Pose(Quat::Identity(), Vec3(-0.45, 0.0, -0.165)),
                             Vec3(0.6, 1.2, 0.03)};
  SimulationOptions reference;
  reference.broad_phase = false;
  const GraspSimulator fast(right_hand(), shape, {table}),
      slow(right_hand(), shape, {table}, reference);
  ASSERT_TRUE(fast.options().broad_phase);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::array<int, 5> outcomes{};
  for (int n = 0; n < pairs; ++n) {
    const Quat q = Quat::UnitRandom();  // Eigen's uniform draw uses std::rand: seeded below
    const Pose object(q, Vec3(-0.3, 0.1, -0.10) + uniform_in(rng, 0.03));
    const auto poses = sample_hand_poses(shape, object, *right_hand().grasp());
    Pose palm = poses[std::size_t(u(rng) * double(poses.size())) % poses.size()].palm;
    const Vec3 axis = uniform_in(rng, 1.0).normalized();
    palm.rotation = Quat(Eigen::AngleAxisd(0.3 * u(rng), axis)) * palm.rotation;
    palm.translation += uniform_in(rng, 0.025);
    if (n % 8 == 0) palm.translation += (0.06 + 0.14 * u(rng)) * uniform_in(rng, 1.0).normalized();
    const GraspOutcome a = fast.simulate(palm, object), b = slow.simulate(palm, object);
    ASSERT_TRUE(same_outcome(a, b)) << "pair " << n;
    ASSERT_EQ(fast.succeeds(palm, object), a.success) << "pair " << n;
    ASSERT_EQ(slow.succeeds(palm, object), a.success) << "pair " << n;
    ++outcomes[static_cast<int>(a.failed)];
  }
  // The outcomes that decide each part of the fast path occur (the box is never grasped by
  // this hand, docs/grasp.md).
  for (const GraspTest t :
       {GraspTest::kPenetration, GraspTest::kNoContact, GraspTest::kForceClosure})
    EXPECT_GT(outcomes[static_cast<int>(t)], 0) << to_string(t);
  if (expect_success) {
    EXPECT_GT(outcomes[static_cast<int>(GraspTest::kNone)], 0);
  }
}

TEST(FastPath, BroadPhaseGivesTheReferenceOutcomesOnTheBox) {
  std::srand(1);
  compare_paths(test::paper_box(), 1500, 1, false);
}

TEST(FastPath, BroadPhaseGivesTheReferenceOutcomesOnTheGlueStickAndTheBall) {
  std::srand(2);
  compare_paths(Cylinder(0.014, 0.1), 600, 2, true);
  std::srand(3);
  compare_paths(Sphere(0.02), 600, 3, true);
}

}  // namespace
}  // namespace ugrasp::grasp
