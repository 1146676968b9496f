// A multi-fingered hand: a palm and finger chains, all driven by one vector of hand motors.
//
// Each finger is a KinematicChain whose *joints* are the hand's motors and whose base (H0) is
// the finger's base in the palm frame, so its frames are palm-frame poses. The motor -> phalanx
// coupling (one tendon driving two or three phalanges, the shared abduction motor) is the
// chain's affine coupling, read from the model file (docs/robot.md for the iCub's).
// The palm frame is the tip of the arm chain named by arm_chain().
//
// Closing: the grasp stage moves the motors along the straight line from an open to a closed
// posture (paper §4.1.2, docs/grasp.md): interpolate(open, closed, s), s in [0, 1].
//
// Thread-safety: immutable after construction; const members are safe from many threads.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ugrasp/robot/chain.hpp"

namespace ugrasp::robot {

struct Finger {
  std::string name;
  KinematicChain chain;  // joints = the hand's motors; frames in the palm frame
};

struct HandPosture {
  std::string name;
  JointVector motors;  // rad
};

/// What the grasp stage needs to know about a hand, beyond its kinematics (the `grasp:` block of
/// a hand in the model file, docs/robot.md). All vectors are in the palm frame.
struct HandGraspSpec {
  /// Unit palm normal: the direction in which the palm moves toward the object it grasps.
  Vec3 approach = Vec3::UnitZ();
  /// Unit vector perpendicular to `approach` from the thumb side toward the fingers' side: the
  /// axis along which thumb and fingers close on the object (hand-pose rolls are taken about
  /// `approach`, lateral offsets along this axis).
  Vec3 closing = Vec3::UnitX();
  /// Where the thumb and the fingers meet half way through the closing motion: the point of
  /// the hand placed on the object when hand poses are sampled.
  Vec3 centre = Vec3::Zero();
  /// Postures the simulated closing interpolates between (linear in motor space, paper
  /// §4.1.2). `closed` should put the flexion motors at their limits, so that a finger that
  /// meets nothing closes completely.
  std::string open = "open";
  std::string closed = "closed";
  /// Motors driving each finger (indices into motors(), per finger in fingers() order). A motor
  /// may drive several fingers (the iCub's abduction and ring/little tendon): each finger stops
  /// on its own contact while the shared motor keeps moving the others.
  std::vector<std::vector<int>> finger_motors;
};

class Hand {
 public:
  /// Throws std::invalid_argument when a finger's joints differ from `motors` or a posture has
  /// the wrong size, or `grasp` names an unknown posture or motor, or lists a finger's motors
  /// without one its links are coupled to.
  Hand(std::string name, std::string arm_chain, std::vector<JointSpec> motors,
       std::vector<Finger> fingers, std::vector<CollisionShape> palm,
       std::vector<HandPosture> postures, std::optional<HandGraspSpec> grasp = std::nullopt);

  const std::string& name() const { return name_; }
  /// Name of the arm chain whose tip is this hand's palm frame.
  const std::string& arm_chain() const { return arm_chain_; }
  int num_motors() const { return static_cast<int>(motors_.size()); }
  const std::vector<JointSpec>& motors() const { return motors_; }
  JointVector lower() const;
  JointVector upper() const;
  const std::vector<Finger>& fingers() const { return fingers_; }
  int num_fingers() const { return static_cast<int>(fingers_.size()); }
  /// Index of the finger named `finger`, or -1.
  int finger_index(std::string_view finger) const;
  /// Palm collision shapes (frame 0 = the palm frame).
  const std::vector<CollisionShape>& palm_collision() const { return palm_; }
  const std::vector<HandPosture>& postures() const { return postures_; }
  /// The posture named `posture`; throws std::out_of_range listing the known names.
  const JointVector& posture(std::string_view posture) const;

  /// The grasp metadata, or nullptr when the model file gives none (the hand cannot grasp).
  const HandGraspSpec* grasp() const { return grasp_ ? &*grasp_ : nullptr; }

  /// Motors at fraction s of the way from `open` to `closed` (linear in motor space).
  static JointVector interpolate(const JointVector& open, const JointVector& closed, double s) {
    return open + s * (closed - open);
  }
  /// Frames of finger `finger` in the palm frame (base, each phalanx, tip); see KinematicChain.
  void finger_frames(int finger, const JointVector& motors, FrameList& out) const {
    fingers_.at(finger).chain.frames(motors, out);
  }
  /// Fingertip position in the palm frame.
  Vec3 fingertip(int finger, const JointVector& motors) const {
    return fingers_.at(finger).chain.tip(motors).translation();
  }

 private:
  std::string name_, arm_chain_;
  std::vector<JointSpec> motors_;
  std::vector<Finger> fingers_;
  std::vector<CollisionShape> palm_;
  std::vector<HandPosture> postures_;
  std::optional<HandGraspSpec> grasp_;

  void check_grasp_spec() const;
};

}  // namespace ugrasp::robot
