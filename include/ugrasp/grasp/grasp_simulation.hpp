// p(S | T, X) of Eq. (8): the simulated closing of the hand at palm pose T on the object at pose
// X, and the three tests of paper §4.1.2.
//
// Closing: the motors move along the straight line from the hand's `open` to its `closed`
// posture, q(s) = q_open + s (q_closed − q_open), s in [0, 1]. A body that touches the object,
// the environment (table, obstacles) or another finger stops the joints that move it
// (SimulationOptions::closing: or their motors, or its whole finger) and keeps its place, while
// the joints beyond it and the other fingers go on; each finger's stop is its last. Contacts
// are located by conservative advancement: from a configuration at distance d, no point of the
// finger can move more than V_f·Δs (V_f bounds every point's speed, from the joint rates and the
// lever arms), so the step Δs = d / V_f is safe; steps are never shorter than s_tolerance, and a
// step that ends in contact is bisected down to s_tolerance. The fingers are tabulated along s
// in the palm frame, and the object and environment are moved into that frame once per call.
// Distances are exact: closed-form for a capsule against a box (a convex piecewise quadratic
// along its axis), a 1-D convex search for a cylinder, closed-form segment–triangle distances
// over a tree of bounding spheres for meshes (FCL's GJK for their depths and contact points, and
// for the palm box);
// a cheap lower bound (the object's bounding sphere, a box's distance) is used while a body is
// far away. SimulationOptions::broad_phase skips the fingers that cannot reach anything.
//
// Success needs, in this order (the first that fails is reported):
//  1. penetration: no hand body overlaps the object or the environment by more than
//     penetration_tolerance in the open hand (closing bodies stop at contact, so only the start
//     can penetrate); for meshes, which FCL treats as surfaces, a body whose centre lies inside
//     the mesh counts as penetrating;
//  2. contact: at least one finger stops on the object;
//  3. timing: the fingers that stop on the object do so within timing_window of s (0.05 in the
//     paper, whose robot cannot feel a contact and stop);
//  4. force closure of the object contacts (fingers and palm bodies within contact_distance of
//     the object), grasp/force_closure.hpp, torque about the object's bounding-box centre
//     divided by its bounding radius.
//
// Thread-safety: a GraspSimulator is immutable; simulate() is const and may run on many threads
// at once. Lifetime: it copies the hand and the object model; nothing refers to the caller's.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/grasp/force_closure.hpp"
#include "ugrasp/grasp/hand_geometry.hpp"
#include "ugrasp/robot/hand.hpp"
#include "ugrasp/shape/any_shape.hpp"

namespace ugrasp::grasp {

/// What a touching body stops during the closing (SimulationOptions::closing).
enum class ClosingModel { kPerJoint, kPerMotor, kWholeFinger };
/// "per-joint", "per-motor", "whole-finger".
const char* to_string(ClosingModel closing);
/// The inverse of to_string(ClosingModel); std::nullopt for any other text.
std::optional<ClosingModel> parse_closing_model(const std::string& text);

/// A known box of the scene (the table, an obstacle), world frame.
struct EnvironmentBox {
  std::string name;
  Pose pose;
  Vec3 size = Vec3::Zero();  ///< full side lengths (m)
};

struct SimulationOptions {
  /// Each finger's contact parameter s is located to within this. Range [1e-6, 1e-3]; default
  /// 1e-4 (the iCub fingertips move at most ~0.2 m per unit s: 20 µm).
  double s_tolerance = 1e-4;
  /// Bodies closer than this to the object when their finger stops are its contacts (m). Range
  /// [1e-5, 5e-3]; default 1 mm.
  double contact_distance = 1e-3;
  /// Overlap of the open hand with the object or the environment tolerated before the grasp
  /// fails as "penetration" (m). Range [0, 5e-3]; default 1 mm.
  double penetration_tolerance = 1e-3;
  /// Largest spread of the fingers' contact parameters (paper §4.1.2: 0.05). Range [0, 1].
  double timing_window = 0.05;
  /// What a body that touches stops (docs/grasp.md measures the three):
  ///  - kPerJoint (default): the joints proximal to it, which move it; the joints beyond it go on
  ///    closing. A tendon-driven finger is underactuated: when the iCub's proximal or medial
  ///    phalanx is blocked the tendon goes on curling the phalanges beyond it (one tendon moves the
  ///    medial and distal joints, another the ring and little fingers' three), and GraspIt!'s
  ///    autoGrasp stops links the same way;
  ///  - kPerMotor: every motor that moves it, with every joint those motors drive (a rigid
  ///    coupling: a blocked medial phalanx also stops the distal one it shares a tendon with);
  ///  - kWholeFinger: every motor of its finger (the paper's "closes the fingers until contact",
  ///    read literally).
  ClosingModel closing = ClosingModel::kPerJoint;
  /// Skip work that provably cannot change the outcome (default true): the whole hand or one
  /// finger whose reach over the free closing (a bounding sphere from the tabulated sweep plus
  /// the Lipschitz margin) meets neither the object's bounding sphere nor an environment box
  /// closes as in the air; finger-pair contacts are reused while the pair's stops are unchanged;
  /// succeeds() stops the penetration test at the first body beyond the tolerance; a mesh query
  /// is cut off above the nearest body already found, and a bisection step stops at the first
  /// touching body. false is the reference path (every query made, meshes' distances from FCL);
  /// both give the same outcomes on primitives (tested on random poses); on meshes the exact
  /// and FCL's distances differ by up to 0.3 µm, which moves a few outcomes (docs/grasp.md).
  bool broad_phase = true;
  FrictionModel friction;
};

/// The test a grasp failed first (GraspOutcome::failed).
enum class GraspTest { kNone, kPenetration, kNoContact, kContactTiming, kForceClosure };
/// "none", "penetration", "no contact", "contact timing", "force closure".
const char* to_string(GraspTest test);

/// What stopped a finger.
enum class FingerStop { kNone, kObject, kEnvironment, kFinger };
const char* to_string(FingerStop stop);

struct Contact {
  Vec3 point = Vec3::Zero();    ///< on the object surface, world frame
  Vec3 normal = Vec3::UnitZ();  ///< the object's outward normal there
  double s = 0.0;               ///< closing parameter when the body stopped (0 for the palm)
  int finger = -1;              ///< -1 for the palm
  std::string body;             ///< the hand body's name
  double distance = 0.0;        ///< gap between body and object at the stop (m)
};

struct GraspOutcome {
  bool success = false;
  GraspTest failed = GraspTest::kNone;
  /// Object contacts (every body within contact_distance at its stop).
  std::vector<Contact> contacts;
  /// Per finger (Hand::fingers() order): the stop parameter (1 = closed without meeting
  /// anything) and what stopped it.
  std::vector<double> finger_s;
  std::vector<FingerStop> finger_stop;
  /// The motors to command: each at its value for the largest stop among the fingers it drives.
  robot::JointVector motors;
  /// Spread of the object contacts' s (the timing test).
  double timing_spread = 0.0;
  /// Deepest overlap of the open hand (m, > 0 when penetrating), and the body.
  double penetration_depth = 0.0;
  std::string penetrating_body;
  ForceClosureResult force_closure;
};

class GraspSimulator {
 public:
  /// Throws std::invalid_argument when the hand has no grasp block (HandGraspSpec) or an option
  /// is out of range.
  GraspSimulator(const robot::Hand& hand, const AnyShape& object,
                 std::vector<EnvironmentBox> environment = {}, SimulationOptions options = {});
  ~GraspSimulator();
  GraspSimulator(GraspSimulator&&) noexcept;
  GraspSimulator& operator=(GraspSimulator&&) noexcept;

  /// The full simulation with every detail (contacts, stops, ε).
  GraspOutcome simulate(const Pose& palm, const Pose& object) const;
  /// p(S | T, X) in {0, 1} (Eq. 8): the same tests, skipping the details once a test fails.
  bool succeeds(const Pose& palm, const Pose& object) const;

  const robot::Hand& hand() const;
  const SimulationOptions& options() const;
  /// Speed bound V_f of each finger (m per unit s).
  const std::vector<double>& finger_speed_bounds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ugrasp::grasp
