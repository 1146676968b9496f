// The simulated closing and the tests of paper §4.1.2 on the iCub right hand.
#include <gtest/gtest.h>
#include <map>

#include <thread>

#include "grasp_test_util.hpp"
#include "ugrasp/io/object_file.hpp"

namespace ugrasp::grasp {
namespace {

using test::hand_pose;
using test::right_hand;

// A box pose away from the origin, rotated: every check below holds in any frame.
const Pose kBoxPose(Quat(Eigen::AngleAxisd(0.7, Vec3(0.2, -0.5, 1.0).normalized())),
                    Vec3(-0.31, 0.12, 0.04));

TEST(HandGeometry, OpenHandDoesNotCollideWithItself) {
  const auto& hand = right_hand();
  const auto bodies = posed_hand(hand, kBoxPose, hand.posture(hand.grasp()->open));
  ASSERT_EQ(bodies.size(), 1u + 4 + 3 + 3 + 3 + 3);
  EXPECT_TRUE(hand_self_collisions(bodies).empty());
  // The check can fail: the middle finger's proximal phalanx moved onto the index's collides.
  auto moved = bodies;
  int index_proximal = -1, middle_proximal = -1;
  for (int i = 0; i < int(moved.size()); ++i) {
    if (moved[i].name == "index_proximal") index_proximal = i;
    if (moved[i].name == "middle_proximal") middle_proximal = i;
  }
  ASSERT_GE(index_proximal, 0);
  ASSERT_GE(middle_proximal, 0);
  moved[middle_proximal].geometry = moved[index_proximal].geometry;
  const auto hits = hand_self_collisions(moved);
  ASSERT_FALSE(hits.empty());
  for (const auto& [i, j] : hits) EXPECT_TRUE(i == middle_proximal || j == middle_proximal);
}

TEST(HandGeometry, BodiesFollowThePalmPose) {
  const auto& hand = right_hand();
  const auto q = hand.posture("pregrasp");
  const auto local = posed_hand(hand, Pose(), q), world = posed_hand(hand, kBoxPose, q);
  for (std::size_t i = 0; i < local.size(); ++i) {
    if (const auto* c = std::get_if<WorldCapsule>(&local[i].geometry)) {
      const auto& w = std::get<WorldCapsule>(world[i].geometry);
      EXPECT_LT((kBoxPose * c->a - w.a).norm(), 1e-12);
      EXPECT_LT((kBoxPose * c->b - w.b).norm(), 1e-12);
    }
  }
}

// The first sampled hand pose (sampling order) on which the simulation succeeds, or -1.
int first_success(const GraspSimulator& sim, const std::vector<HandPoseCandidate>& poses,
                  const Pose& object) {
  for (std::size_t i = 0; i < poses.size(); ++i)
    if (sim.succeeds(poses[i].palm, object)) return int(i);
  return -1;
}

// A sphere's orientation and a cylinder's angle about its axis are unobservable: two object
// poses that differ only by them give the same candidates (palm poses and approaches), while a
// box turned about its axis by 30 degrees gives candidates turned with it.
TEST(HandPoses, UnobservableRotationsDoNotMoveTheCandidates) {
  const auto& spec = *right_hand().grasp();
  const Vec3 at(-0.3, 0.1, -0.1);
  const Quat tilt(Eigen::AngleAxisd(0.4, Vec3(1, 2, 0).normalized()));
  const Quat turned = tilt * Quat(Eigen::AngleAxisd(1.1, Vec3::UnitZ()));
  const auto same = [&](const AnyShape& shape, const Quat& a, const Quat& b) {
    const auto pa = sample_hand_poses(shape, Pose(a, at), spec);
    const auto pb = sample_hand_poses(shape, Pose(b, at), spec);
    EXPECT_EQ(pa.size(), pb.size());
    int equal = 0;
    for (std::size_t i = 0; i < pa.size() && i < pb.size(); ++i)
      equal += (pa[i].palm.translation - pb[i].palm.translation).norm() < 1e-12 &&
               pa[i].palm.rotation.angularDistance(pb[i].palm.rotation) < 1e-9 &&
               (pa[i].approach - pb[i].approach).norm() < 1e-12;
    return equal;
  };
  const Quat random_rotation(Eigen::AngleAxisd(2.3, Vec3(-1, 0.5, 3).normalized()));
  EXPECT_EQ(same(Sphere(0.02), Quat::Identity(), random_rotation), 336);
  EXPECT_EQ(same(Cylinder(0.014, 0.1), tilt, turned), 240);
  // The cylinder's axis is observable: tilting it moves the candidates.
  EXPECT_EQ(same(Cylinder(0.014, 0.1), Quat::Identity(), tilt), 0);
  EXPECT_EQ(same(test::paper_box(), tilt, turned), 0);
  // The candidates of a cylinder approach along its axis and perpendicular to it.
  const Vec3 axis = turned * Vec3::UnitZ();
  for (const auto& c : sample_hand_poses(Cylinder(0.014, 0.1), Pose(turned, at), spec)) {
    const double along = std::abs(c.approach.dot(axis));
    EXPECT_TRUE(std::abs(along - 1) < 1e-12 || along < 1e-12) << c.direction;
  }
}

TEST(GraspSimulation, ASuccessfulGraspPassesAllTestsWithContactsOnTheSurface) {
  const AnyShape stick = Cylinder(0.014, 0.1);  // data/objects/glue_stick.yaml's size
  const GraspSimulator sim(right_hand(), stick);
  HandPoseOptions ho;
  ho.standoffs = {0.01, 0.02};
  const auto poses = sample_hand_poses(stick, kBoxPose, *right_hand().grasp(), ho);
  const int i = first_success(sim, poses, kBoxPose);
  ASSERT_GE(i, 0);
  const GraspOutcome o = sim.simulate(poses[i].palm, kBoxPose);
  EXPECT_TRUE(o.success) << to_string(o.failed);
  EXPECT_EQ(o.failed, GraspTest::kNone);
  EXPECT_TRUE(o.force_closure.force_closure);
  EXPECT_GT(o.force_closure.epsilon, 0.0);
  EXPECT_GE(o.contacts.size(), 3u);
  EXPECT_LE(o.penetration_depth, sim.options().penetration_tolerance);
  // Contacts lie on the cylinder's surface with its outward normals, in the world.
  for (const auto& c : o.contacts) {
    const Vec3 local = kBoxPose.inverse_apply(c.point);
    const double radial = std::hypot(local.x(), local.y()) - 0.014;
    const double axial = std::abs(local.z()) - 0.05;
    EXPECT_LT(std::min(std::abs(radial), std::abs(axial)), 1e-6) << c.body;
    EXPECT_LE(std::max(radial, axial), 1e-6) << c.body;
    EXPECT_NEAR(c.normal.norm(), 1.0, 1e-9);
    EXPECT_LE(c.distance, sim.options().contact_distance);
  }
  // The same relative placement in another frame gives the same verdict.
  const Pose moved(Quat(Eigen::AngleAxisd(-1.1, Vec3::UnitX())), Vec3(0.5, -0.2, 0.3));
  const Pose relative = kBoxPose.inverse() * poses[i].palm;
  EXPECT_TRUE(sim.succeeds(moved * relative, moved));
}

// Top grasp across the box's 35 mm side, palm 2 cm above the top face.
Pose top_grasp(const AnyShape& box) {
  return kBoxPose * hand_pose(box, -Vec3::UnitZ(), Vec3::UnitY(), 0.02, 0.0);
}

TEST(GraspSimulation, SameHandPoseFifteenCentimetresAwayHasNoContact) {
  const AnyShape box = test::paper_box();
  const GraspSimulator sim(right_hand(), box);
  Pose far = top_grasp(box);
  far.translation += 0.15 * (kBoxPose.rotation * Vec3::UnitZ());  // back along the approach
  const GraspOutcome o = sim.simulate(far, kBoxPose);
  EXPECT_FALSE(o.success);
  EXPECT_EQ(o.failed, GraspTest::kNoContact);
  EXPECT_TRUE(o.contacts.empty());
  // Sideways too (the sphere pre-check and the full closing agree).
  Pose side = top_grasp(box);
  side.translation += 0.15 * (kBoxPose.rotation * Vec3::UnitY());
  EXPECT_EQ(sim.simulate(side, kBoxPose).failed, GraspTest::kNoContact);
}

TEST(GraspSimulation, PalmStartingInsideTheObjectPenetrates) {
  const AnyShape box = test::paper_box();
  const GraspSimulator sim(right_hand(), box);
  Pose inside = top_grasp(box);
  inside.translation -= 0.04 * (kBoxPose.rotation * Vec3::UnitZ());  // palm 2 cm into the box
  // and 3 cm along the fingers, so that the palm box (which ends at x = 6.7 mm, before the
  // grasp centre) is over the box's top face.
  inside.translation += 0.03 * (inside.rotation * Vec3::UnitX());
  const GraspOutcome o = sim.simulate(inside, kBoxPose);
  EXPECT_EQ(o.failed, GraspTest::kPenetration);
  EXPECT_GT(o.penetration_depth, 0.01);
  // 2 cm above, nothing overlaps.
  EXPECT_LE(sim.simulate(top_grasp(box), kBoxPose).penetration_depth, 0.0);
}

TEST(GraspSimulation, FingersMeetingTheObjectAtVeryDifferentTimesFail) {
  // On a 4 cm ball many sampled grasps close completely but the fingers arrive at very
  // different s: every such case has a spread beyond the window, holds with all its contacts,
  // and passes once the window is as wide as the closing.
  const AnyShape ball = Sphere(0.02);
  const GraspSimulator sim(right_hand(), ball);
  SimulationOptions wide;
  wide.timing_window = 1.0;
  const GraspSimulator lenient(right_hand(), ball, {}, wide);
  HandPoseOptions ho;
  ho.standoffs = {0.005, 0.01, 0.02};
  int timing = 0;
  for (const auto& p : sample_hand_poses(ball, kBoxPose, *right_hand().grasp(), ho)) {
    const GraspOutcome o = sim.simulate(p.palm, kBoxPose);
    if (o.failed != GraspTest::kContactTiming) continue;
    ++timing;
    EXPECT_GT(o.timing_spread, sim.options().timing_window);
    EXPECT_TRUE(o.force_closure.force_closure);
    EXPECT_TRUE(lenient.succeeds(p.palm, kBoxPose));
  }
  EXPECT_GE(timing, 10);
}

// The ring finger's three joints share one motor. Top grasp of the box, palm 4 mm above it: the
// ring's proximal phalanx lands on the top face first. Per joint, the joints beyond it go on and
// its distal phalanx wraps the far face later; per motor, the blocked phalanx stops the motor and
// with it the whole finger at that instant.
TEST(GraspSimulation, PerJointClosingWrapsThePhalangesBeyondABlockedOne) {
  const AnyShape box = test::paper_box();
  const Pose palm = test::hand_pose(box, -Vec3::UnitZ(), Vec3::UnitY(), 0.004, 0.008);
  const auto ring_contacts = [&](ClosingModel closing) {
    SimulationOptions o;
    o.closing = closing;
    std::map<std::string, double> s;
    for (const auto& c : GraspSimulator(right_hand(), box, {}, o).simulate(palm, Pose()).contacts)
      if (c.body.starts_with("ring_")) s[c.body] = c.s;
    return s;
  };
  const auto joint = ring_contacts(ClosingModel::kPerJoint);
  ASSERT_TRUE(joint.contains("ring_proximal"));
  ASSERT_TRUE(joint.contains("ring_distal"));
  EXPECT_GT(joint.at("ring_distal"), joint.at("ring_proximal") + 0.1);
  const auto motor = ring_contacts(ClosingModel::kPerMotor);
  ASSERT_TRUE(motor.contains("ring_proximal"));
  EXPECT_DOUBLE_EQ(motor.at("ring_proximal"), joint.at("ring_proximal"));
  EXPECT_FALSE(motor.contains("ring_distal"));
  for (const auto& [body, s] : motor) EXPECT_EQ(s, motor.at("ring_proximal")) << body;
}

TEST(GraspSimulation, ContactsAreLocatedToTheTolerance) {
  // Whole fingers stop, so a finger's configuration at its stop is the plain interpolation at
  // that s, which the check below recomputes independently.
  const AnyShape box = test::paper_box();
  SimulationOptions whole;
  whole.closing = ClosingModel::kWholeFinger;
  const GraspSimulator sim(right_hand(), box, {}, whole);
  const Pose palm = top_grasp(box);
  const GraspOutcome o = sim.simulate(palm, kBoxPose);
  const auto& hand = right_hand();
  const auto& spec = *hand.grasp();
  const auto open = hand.posture(spec.open), closed = hand.posture(spec.closed);
  const Body object_box{"box", -1, 0, WorldBox{kBoxPose, std::get<Box>(box).sides()}};
  const double tol = sim.options().s_tolerance;
  int checked = 0;
  for (int f = 0; f < hand.num_fingers(); ++f) {
    if (o.finger_stop[f] != FingerStop::kObject || o.finger_s[f] <= 0.0) continue;
    const auto finger_gap = [&](double s) {
      double d = 1e9;
      for (const auto& b : posed_hand(hand, palm, robot::Hand::interpolate(open, closed, s)))
        if (b.finger == f) d = std::min(d, body_distance(b, object_box));
      return d;
    };
    EXPECT_GT(finger_gap(o.finger_s[f]), 0.0) << f;
    EXPECT_LE(finger_gap(o.finger_s[f] + 1.01 * tol), 1e-9) << f;
    ++checked;
  }
  EXPECT_GE(checked, 2);
}

TEST(GraspSimulation, TableStopsFingersAndAHandInTheTablePenetrates) {
  const AnyShape box = test::paper_box();
  // The box rests on a table; a side grasp low on the box sends fingers into the table.
  const Pose object(Quat::Identity(), Vec3(-0.3, 0.1, -0.15 + 0.0425));
  const EnvironmentBox table{"table", Pose(Quat::Identity(), Vec3(-0.45, 0, -0.165)),
                             Vec3(0.6, 1.2, 0.03)};
  const GraspSimulator with_table(right_hand(), box, {table});
  const GraspSimulator without(right_hand(), box);
  Pose low = object * hand_pose(box, Vec3::UnitX(), Vec3::UnitZ(), 0.0, 0.0);
  low.translation.z() -= 0.03;
  const GraspOutcome a = with_table.simulate(low, object), b = without.simulate(low, object);
  EXPECT_EQ(a.failed, GraspTest::kPenetration);
  EXPECT_NE(a.penetrating_body.find("table"), std::string::npos);
  EXPECT_GT(a.penetration_depth, b.penetration_depth);
}

TEST(GraspSimulation, MeshObjectBodyInsideIsPenetration) {
  const auto horse = io::load_object_file(std::string(UGRASP_DATA_DIR) + "/objects/horse.yaml");
  const GraspSimulator sim(right_hand(), horse.shape);
  const Pose object(Quat::Identity(), Vec3(-0.3, 0.1, 0.0));
  // A palm centred on the horse's centre: inside the surface (FCL alone sees no overlap of a
  // body fully inside a triangle surface).
  const Vec3 c =
      std::visit([](const auto& s) { return Vec3(s.bounding_box().center()); }, horse.shape);
  Pose palm(Quat::Identity(), object * c);
  // The palm box centre onto the horse's centre.
  palm.translation -=
      std::get<robot::Box>(right_hand().palm_collision()[0].geometry).pose.translation;
  EXPECT_EQ(sim.simulate(palm, object).failed, GraspTest::kPenetration);
  // Some top grasp of the horse runs to the end without throwing and reports contacts.
  int with_contacts = 0;
  for (double lateral : {-0.01, 0.0, 0.01})
    for (double standoff : {0.0, 0.01}) {
      const Pose p =
          object * hand_pose(horse.shape, -Vec3::UnitZ(), Vec3::UnitX(), standoff, lateral);
      with_contacts += sim.simulate(p, object).contacts.empty() ? 0 : 1;
    }
  EXPECT_GT(with_contacts, 0);
}

TEST(GraspSimulation, SameAnswerFromManyThreads) {
  const AnyShape box = Cylinder(0.014, 0.1);
  const GraspSimulator sim(right_hand(), box);
  HandPoseOptions ho;
  ho.standoffs = {0.01, 0.02};
  const auto poses = sample_hand_poses(box, kBoxPose, *right_hand().grasp(), ho);
  std::vector<int> serial(poses.size()), parallel(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i)
    serial[i] = static_cast<int>(sim.simulate(poses[i].palm, kBoxPose).failed);
  std::vector<std::thread> pool;
  for (int t = 0; t < 4; ++t)
    pool.emplace_back([&, t] {
      for (std::size_t i = t; i < poses.size(); i += 4)
        parallel[i] = static_cast<int>(sim.simulate(poses[i].palm, kBoxPose).failed);
    });
  for (auto& th : pool) th.join();
  EXPECT_EQ(serial, parallel);
  int successes = 0;
  for (int v : serial) successes += v == 0;
  EXPECT_GT(successes, 0);
  EXPECT_LT(successes, int(poses.size()));
}

}  // namespace
}  // namespace ugrasp::grasp
