// Why the simulated iCub hand rarely succeeds (issue 11): every sampled hand pose of the four
// objects at one object pose, each failure split by its cause (docs/grasp.md "Why the hand
// fails"). The table is printed; the assertions pin what explains it.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <set>
#include <string>

#include "grasp_test_util.hpp"
#include "ugrasp/io/object_file.hpp"

namespace ugrasp::grasp::failure_diagnosis {
namespace {

using test::right_hand;

const Pose kObjectPose(Quat(Eigen::AngleAxisd(0.7, Vec3(0.2, -0.5, 1.0).normalized())),
                       Vec3(-0.31, 0.12, 0.04));

AnyShape horse() {
  return io::load_object_file(std::string(UGRASP_DATA_DIR) + "/objects/horse.yaml").shape;
}

// Causes, finest first.
enum Cause {
  kSuccess,
  kPalmPenetrates,    // the palm box overlaps the object in the open hand
  kThumbPenetrates,   // a thumb phalanx does
  kFingerPenetrates,  // another finger's phalanx does
  kNoContact,         // nothing touches
  kOneBody,           // contacts on one side only: bodies of one finger (or the palm alone)
  kTwoSides,          // two fingers/palm touch, no force closure
  kThreeOrMore,       // three or more fingers/palm touch, no force closure
  kTiming,            // force closure, but not within the timing window
  kCauses
};
const char* kCauseNames[kCauses] = {"success",     "palm pen.",   "thumb pen.",
                                    "finger pen.", "no contact",  "1 finger",
                                    "2 fingers",   ">=3 fingers", "timing"};

struct Tally {
  std::array<int, kCauses> cause{};
  int poses = 0;
  // Over the poses past the penetration test: fingers (of 5) that never touch the object and
  // stop on nothing (closed in the air), fingers stopped by another finger before any object
  // contact, and the same for the pairs of neighbouring long fingers (side by side).
  int finger_free = 0, finger_on_finger = 0, neighbour_stops = 0, closed_poses = 0;
  int inward_normals = 0;
};

Cause cause_of(const GraspOutcome& o) {
  switch (o.failed) {
    case GraspTest::kNone:
      return kSuccess;
    case GraspTest::kPenetration:
      if (o.penetrating_body == "palm") return kPalmPenetrates;
      return o.penetrating_body.starts_with("thumb") ? kThumbPenetrates : kFingerPenetrates;
    case GraspTest::kNoContact:
      return kNoContact;
    case GraspTest::kContactTiming:
      return kTiming;
    case GraspTest::kForceClosure: {
      std::set<int> sides;
      for (const auto& c : o.contacts) sides.insert(c.finger);
      return sides.size() <= 1 ? kOneBody : sides.size() == 2 ? kTwoSides : kThreeOrMore;
    }
  }
  return kSuccess;
}

Tally diagnose(const AnyShape& shape, const SimulationOptions& so, const HandPoseOptions& ho) {
  const GraspSimulator sim(right_hand(), shape, {}, so);
  Tally t;
  for (const auto& p : sample_hand_poses(shape, kObjectPose, *right_hand().grasp(), ho)) {
    const GraspOutcome o = sim.simulate(p.palm, kObjectPose);
    ++t.poses;
    ++t.cause[cause_of(o)];
    if (o.failed == GraspTest::kPenetration) continue;
    ++t.closed_poses;
    // A convex object's outward normal at a contact points away from its centre.
    if (!std::holds_alternative<TriangleMesh>(shape))
      for (const auto& c : o.contacts)
        if (c.normal.dot(c.point - kObjectPose.translation) <= 0.0) ++t.inward_normals;
    for (int f = 0; f < int(o.finger_stop.size()); ++f) {
      bool touches = false;
      for (const auto& c : o.contacts) touches = touches || c.finger == f;
      if (!touches && o.finger_stop[f] == FingerStop::kNone) ++t.finger_free;
      if (o.finger_stop[f] == FingerStop::kFinger) {
        ++t.finger_on_finger;
        if (f >= 2) ++t.neighbour_stops;  // middle, ring, little: never the thumb's opposite
      }
    }
  }
  return t;
}

void print(const char* name, const Tally& t) {
  std::printf("| %s | %d |", name, t.poses);
  for (int c = 0; c < kCauses; ++c) std::printf(" %d |", t.cause[c]);
  std::printf(" %d/%d | %d/%d |\n", t.finger_free, 5 * t.closed_poses, t.finger_on_finger,
              5 * t.closed_poses);
}

struct Object {
  const char* name;
  AnyShape shape;
};

std::vector<Object> objects() {
  return {{"box", test::paper_box()},
          {"glue stick", Cylinder(0.014, 0.1)},
          {"ball", Sphere(0.02)},
          {"horse", horse()}};
}

void print_header() {
  std::printf("| object | poses |");
  for (const char* n : kCauseNames) std::printf(" %s |", n);
  std::printf(" fingers in the air | fingers stopped by a finger |\n");
}

TEST(FailureDiagnosis, CausesOverThePlannersSampledPosesSlow) {
  // The planner's candidates (HandPoseOptions defaults: standoffs 5, 20 mm; offsets -1, 0, 1 cm).
  print_header();
  for (const auto& [name, shape] : objects()) {
    const Tally t = diagnose(shape, {}, {});
    print(name, t);
    EXPECT_EQ(t.inward_normals, 0) << name;
    EXPECT_EQ(t.cause[kPalmPenetrates] + t.cause[kNoContact], name == std::string("horse") ? 1 : 0)
        << name << ": the standoffs put the palm neither inside nor far from the object";
  }
}

TEST(FailureDiagnosis, SideBySideFingersCloseFullyInTheAir) {
  // The hand closing on nothing. The middle and ring fingers, side by side (open: 2.8 mm apart,
  // their flexion planes 5 deg from parallel), used to touch sideways at s = 0.273 and stop
  // there: every grasp had them frozen at a quarter of their closing. They slide past each
  // other (docs/grasp.md "Why the hand fails"): they close to s = 1. The thumb still stops on
  // the fingers it lands on.
  const GraspSimulator sim(right_hand(), Sphere(0.01));
  const Pose far(Quat::Identity(), Vec3(10.0, 0.0, 0.0));
  const GraspOutcome o = sim.simulate(Pose(), far);
  for (int f = 0; f < right_hand().num_fingers(); ++f)
    std::printf("%s: s %.3f, stopped by %s\n", right_hand().fingers()[f].name.c_str(),
                o.finger_s[f], to_string(o.finger_stop[f]));
  const auto& hand = right_hand();
  EXPECT_EQ(o.finger_s[hand.finger_index("middle")], 1.0);
  EXPECT_EQ(o.finger_stop[hand.finger_index("middle")], FingerStop::kNone);
  EXPECT_EQ(o.finger_s[hand.finger_index("index")], 1.0);
  EXPECT_EQ(o.finger_stop[hand.finger_index("thumb")], FingerStop::kFinger);
}

TEST(FailureDiagnosis, FlexionPlanesOfTheIcubFingers) {
  // Each finger's flexion plane through its tip at s = 0, 1/2, 1: the four long fingers are
  // within 12.3 deg of each other, the thumb 27.9 deg or more from each, on either side of the
  // simulation's 15 deg side-by-side limit.
  const auto& hand = right_hand();
  const auto& g = *hand.grasp();
  std::vector<Vec3> tips[3];
  for (int i = 0; i < 3; ++i) {
    tips[i].resize(hand.num_fingers());
    for (const auto& b : posed_hand(
             hand, Pose(),
             robot::Hand::interpolate(hand.posture(g.open), hand.posture(g.closed), 0.5 * i)))
      if (b.finger >= 0 && b.name.ends_with("_distal"))
        tips[i][b.finger] = std::get<WorldCapsule>(b.geometry).b;
  }
  std::vector<Vec3> n;
  for (int f = 0; f < hand.num_fingers(); ++f)
    n.push_back((tips[1][f] - tips[0][f]).cross(tips[2][f] - tips[0][f]).normalized());
  const int thumb = hand.finger_index("thumb");
  for (int f = 0; f < hand.num_fingers(); ++f)
    for (int h = f + 1; h < hand.num_fingers(); ++h) {
      const double deg = std::acos(std::min(1.0, std::abs(n[f].dot(n[h])))) * 180.0 / M_PI;
      if (f == thumb || h == thumb)
        EXPECT_GT(deg, 27.0) << f << "-" << h;
      else
        EXPECT_LT(deg, 12.5) << f << "-" << h;
    }
}

}  // namespace
}  // namespace ugrasp::grasp::failure_diagnosis
