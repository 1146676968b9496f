// A robot as data: named kinematic chains, hands and cameras, loaded from a YAML model file
// (format "ugrasp.robot/1"; the iCub is data/robots/icub.yaml, docs/robot.md describes the
// format). Nothing here knows about the iCub: another robot is another file.
//
// Loading never half-succeeds: a missing, malformed or unknown key throws ugrasp::InputError
// naming the file and the key path, e.g. "icub.yaml: chains.right_arm.links[3].d: missing".
//
// Thread-safety: a loaded RobotModel is immutable; share it freely between threads.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "ugrasp/robot/chain.hpp"
#include "ugrasp/robot/hand.hpp"

namespace ugrasp::robot {

/// Pinhole camera with radial-tangential distortion (OpenCV's model and coefficient order).
struct CameraIntrinsics {
  int width = 0, height = 0;  // pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> distortion;  // k1, k2, p1, p2[, k3]
};

/// A camera whose optical frame (x right, y down, z along the optical axis) is the tip of `chain`.
struct Camera {
  std::string name;
  std::string chain;
  CameraIntrinsics intrinsics;
};

struct RobotModel {
  std::string name;
  std::string file;  // where it was loaded from (for messages)
  std::vector<KinematicChain> chains;
  std::vector<Hand> hands;
  std::vector<Camera> cameras;

  /// The chain named `chain`, or a finger chain written "<hand>.<finger>" (joints = the hand's
  /// motors, frames in the palm frame). Throws InputError(file, ...) listing the known names.
  const KinematicChain& chain(std::string_view chain) const;
  const Hand& hand(std::string_view hand) const;
  const Camera& camera(std::string_view camera) const;
  /// nullptr when absent (no "<hand>.<finger>" lookup).
  const KinematicChain* find_chain(std::string_view chain) const;
  const Hand* find_hand(std::string_view hand) const;
  /// Every name chain() accepts, in file order.
  std::vector<std::string> chain_names() const;
};

/// Reads and validates a model file; error messages start with `path`.
RobotModel load_robot_model(const std::string& path);
/// Same from YAML text; `label` names the source in error messages.
RobotModel parse_robot_model(const std::string& yaml_text, const std::string& label);

}  // namespace ugrasp::robot
