// The simulation's fast paths against references: the closed-form capsule-box distance against
// dense sampling, the segment-mesh distance against brute force, dense sampling and FCL, and
// SimulationOptions::broad_phase against the reference path (every query made) on random hand
// and object poses.
#include <gtest/gtest.h>

#include <fcl/geometry/shape/capsule.h>
#include <fcl/narrowphase/distance.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "../../src/grasp/mesh_distance.hpp"
#include "../../src/grasp/segment_math.hpp"
#include "grasp_test_util.hpp"
#include "ugrasp/io/object_file.hpp"
#include "ugrasp/shape/fcl_geometry.hpp"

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

const TriangleMesh& horse_mesh() {
  static const TriangleMesh mesh = std::get<TriangleMesh>(
      io::load_object_file(std::string(UGRASP_DATA_DIR) + "/objects/horse.yaml").shape);
  return mesh;
}

double brute_force_segment_mesh(const TriangleMesh& mesh, const Vec3& a, const Vec3& b) {
  double best = 1e300;
  const auto& v = mesh.vertices();
  for (const auto& t : mesh.triangles())
    best = std::min(best, detail::segment_triangle_distance(a, b, v[t[0]], v[t[1]], v[t[2]]));
  return best;
}

// Segments around the horse (the bounding box grown by 2 cm, up to 4 cm long): the tree's answer
// is the brute-force minimum over the triangles bit for bit, with and without a cut-off; the
// closed form lies between the densely sampled distance and that less half the spacing; FCL's
// capsule-BVH distance (what the simulation used before) agrees to 10 nm.
TEST(FastPath, SegmentMeshDistanceIsExactOnTheHorse) {
  const TriangleMesh& mesh = horse_mesh();
  const detail::SegmentMeshDistance tree(mesh);
  const Eigen::AlignedBox3d box = mesh.bounding_box();
  const FclGeometry fcl_mesh = fcl_geometry(mesh);
  constexpr double kRadius = 1e-3;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int pierced = 0, apart = 0, compared_with_fcl = 0;
  double worst_fcl = 0.0;
  for (int n = 0; n < 400; ++n) {
    Vec3 centre;
    for (int i = 0; i < 3; ++i) centre[i] = box.min()[i] - 0.02 + u(rng) * (box.sizes()[i] + 0.04);
    const Vec3 half = 0.02 * u(rng) * uniform_in(rng, 1.0).normalized();
    const Vec3 a = centre - half, b = centre + half;
    const double exact = tree.distance(a, b);
    ASSERT_EQ(exact, brute_force_segment_mesh(mesh, a, b)) << n;
    const double cutoff = 0.03 * u(rng);
    ASSERT_EQ(tree.distance(a, b, cutoff),
              exact < cutoff ? exact : std::numeric_limits<double>::infinity())
        << n;
    // Dense samples of the segment against every triangle: the distance is 1-Lipschitz in t.
    constexpr int kSamples = 300;
    double sampled = 1e300;
    const auto& v = mesh.vertices();
    for (int i = 0; i <= kSamples; ++i) {
      const Vec3 p = a + (double(i) / kSamples) * (b - a);
      for (const auto& t : mesh.triangles())
        sampled = std::min(sampled, detail::point_triangle_distance(p, v[t[0]], v[t[1]], v[t[2]]));
    }
    ASSERT_LE(exact, sampled + 1e-15) << n;
    ASSERT_GE(exact, sampled - 0.5 * (b - a).norm() / kSamples - 1e-15) << n;
    (exact == 0.0 ? pierced : apart) += 1;
    if (exact > 2.0 * kRadius && (b - a).norm() > 1e-3) {
      fcl::DistanceRequestd request;
      request.gjk_solver_type = fcl::GST_INDEP;
      request.distance_tolerance = 1e-9;
      fcl::DistanceResultd result;
      fcl::Transform3d tf = fcl::Transform3d::Identity();
      tf.translation() = centre;
      tf.linear() = Quat::FromTwoVectors(Vec3::UnitZ(), b - a).toRotationMatrix();
      const auto placed = std::make_shared<fcl::Capsuled>(kRadius, (b - a).norm());
      fcl::distance(fcl_mesh.get(), fcl::Transform3d::Identity(), placed.get(), tf, request,
                    result);
      worst_fcl = std::max(worst_fcl, std::abs(result.min_distance - (exact - kRadius)));
      ++compared_with_fcl;
    }
  }
  EXPECT_GT(pierced, 20);
  EXPECT_GT(apart, 200);
  EXPECT_GT(compared_with_fcl, 100);
  EXPECT_LT(worst_fcl, 1e-6);
  // The check can fail: the same segment against the mesh scaled by 1.01 is another distance.
  const Vec3 a(box.max().x() + 0.01, 0.0, 0.0), b = a + Vec3(0.0, 0.0, 0.01);
  EXPECT_GT(
      std::abs(detail::SegmentMeshDistance(mesh.scaled(1.01)).distance(a, b) - tree.distance(a, b)),
      1e-5);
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

// On a mesh the fast path's distances are the closed form's, the reference path's FCL's (GJK,
// within 0.3 µm of it above): outcomes could differ only where a finger's stop or a contact's
// 1 mm test falls that close to a boundary. On 200 random horse poses (as above) they never do;
// the only differences are the reference path's "penetration" of a palm whose centre lies
// outside the mesh's bounding box (the inside-the-mesh test takes the nearest face's normal, which
// can face away at an edge; the fast path asks it only for a palm near the bounding box).
TEST(FastPath, MeshDistancesGiveTheFclOutcomesOnTheHorse) {
  std::srand(4);
  const TriangleMesh& mesh = horse_mesh();
  const AnyShape horse = mesh;
  const EnvironmentBox table{"table", Pose(Quat::Identity(), Vec3(-0.45, 0.0, -0.165)),
                             Vec3(0.6, 1.2, 0.03)};
  SimulationOptions reference;
  reference.broad_phase = false;
  const GraspSimulator fast(right_hand(), horse, {table}),
      slow(right_hand(), horse, {table}, reference);
  const Vec3 palm_centre =
      std::get<robot::Box>(right_hand().palm_collision()[0].geometry).pose.translation;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::array<int, 5> outcomes{};
  int same = 0, palm_outside_box = 0;
  constexpr int kPairs = 200;
  for (int n = 0; n < kPairs; ++n) {
    const Quat q = Quat::UnitRandom();
    const Pose object(q, Vec3(-0.3, 0.1, -0.05) + uniform_in(rng, 0.02));
    const auto poses = sample_hand_poses(horse, object, *right_hand().grasp());
    Pose palm = poses[std::size_t(u(rng) * double(poses.size())) % poses.size()].palm;
    const Vec3 axis = uniform_in(rng, 1.0).normalized();
    palm.rotation = Quat(Eigen::AngleAxisd(0.3 * u(rng), axis)) * palm.rotation;
    palm.translation += uniform_in(rng, 0.025);
    const GraspOutcome a = fast.simulate(palm, object), b = slow.simulate(palm, object);
    ASSERT_EQ(fast.succeeds(palm, object), a.success) << "pair " << n;
    ++outcomes[static_cast<int>(a.failed)];
    if (a.failed == b.failed && a.finger_s == b.finger_s && a.finger_stop == b.finger_stop &&
        a.contacts.size() == b.contacts.size()) {
      ++same;
      continue;
    }
    const bool outside = !mesh.bounding_box().contains(object.inverse_apply(palm * palm_centre));
    EXPECT_TRUE(b.failed == GraspTest::kPenetration && std::isinf(b.penetration_depth) &&
                b.penetrating_body == right_hand().palm_collision()[0].name && outside)
        << "pair " << n << ": " << to_string(a.failed) << " vs " << to_string(b.failed) << " "
        << b.penetrating_body;
    palm_outside_box += outside;
  }
  EXPECT_EQ(same + palm_outside_box, kPairs);
  EXPECT_GT(same, 180);
  // The sample meets every outcome but "no contact": since side-by-side fingers slide past each
  // other (docs/grasp.md "Why the hand fails, by cause") a closing that reaches the horse's
  // bounding box touches it.
  std::printf("outcomes: %d %d %d %d %d\n", outcomes[0], outcomes[1], outcomes[2], outcomes[3],
              outcomes[4]);
  for (const GraspTest t : {GraspTest::kNone, GraspTest::kPenetration, GraspTest::kContactTiming,
                            GraspTest::kForceClosure})
    EXPECT_GT(outcomes[static_cast<int>(t)], 0) << to_string(t);
}

}  // namespace
}  // namespace ugrasp::grasp
