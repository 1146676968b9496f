// Scene files (`format: ugrasp.scene/1`, YAML; docs/scenes.md): what is known about the world
// before the object is seen -- the robot and the arm that reaches, its start posture, the table
// and the obstacles as boxes known exactly, the object's model, and optionally a recorded stereo
// pair and the ground-truth object pose.
//
//   format: ugrasp.scene/1
//   robot: ../robots/icub.yaml            # required; must exist
//   arm: right                            # required; chains "<arm>_arm" and "<arm>_hand"
//   start_joints: [0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0]   # rad, optional
//   table: {position: [x, y, z], orientation: [w, x, y, z], size: [sx, sy, sz]}   # required
//   obstacles: [{name: shelf, position: [...], size: [...]}]                       # optional
//   object: box:0.055,0.035,0.085         # shape SPEC or object file, optional
//   camera: {calibration: calib.yaml, images: {left: l.png, right: r.png}, roi: [x, y, w, h],
//            left_pose: {position: [...], orientation: [...]}}   # or head_joints: [...]
//     # a scene to render (ugrasp render) gives only left_pose or head_joints
//   truth: {position: [...], orientation: [...]}                 # optional
//
// Poses map box/object/camera frames into the world (the robot's root frame): p_world = R p + t.
// Relative paths are relative to the scene file's directory and are returned resolved (joined to
// that directory, lexically normalised). The robot file and the object are checked here (the
// file exists; the SPEC builds a shape); the robot model itself is read by the caller, and the
// joint counts are checked against its chains there. Every error is an InputError naming the
// scene file, the line and the key, e.g. "s.yaml: line 4: unknown key 'table.colour' (allowed:
// position, orientation, size)".
//
// Thread-safety: the functions are reentrant. Lifetime: a Scene is a value owning its strings.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "ugrasp/core/pose.hpp"

namespace ugrasp::io {

/// A box known exactly: the pose of its centre (axes along its edges) and full side lengths.
struct SceneBox {
  /// "table" for the table; an obstacle's `name`, or "obstacles[i]" when it has none.
  std::string name;
  Pose pose;                 ///< centre and orientation in the world
  Vec3 size = Vec3::Zero();  ///< full side lengths along the box's own x, y, z (m), each > 0
};

/// A recorded stereo pair and where the cameras were; or, for a scene to render, only where the
/// cameras are (calibration, images and roi are then all absent: empty strings, zero roi).
struct SceneCamera {
  std::string calibration;  ///< OpenCV stereo calibration file, resolved (not opened here)
  std::string left_image;   ///< resolved (not opened here)
  std::string right_image;  ///< resolved (not opened here)
  /// Table rectangle in the left image, pixels: x, y >= 0 and w, h > 0 (checked against the
  /// image size when the image is read).
  std::array<int, 4> roi{};
  /// Whether the block records a pair (calibration, images and roi are given, all three).
  bool recorded() const { return !left_image.empty(); }
  /// Exactly one of the next two is set: the left camera's optical frame (x right, y down,
  /// z forward) in the world, or the robot's head joints (rad, in the eye chains' robot-joint
  /// order; the count is checked against the chains by the caller).
  std::optional<Pose> left_pose;
  std::vector<double> head_joints;
};

struct Scene {
  std::string path;                  ///< the scene file (as given to the loader)
  std::string robot;                 ///< robot model file, resolved; the file exists
  std::string arm;                   ///< e.g. "right": chain "<arm>_arm", hand "<arm>_hand"
  std::vector<double> start_joints;  ///< rad, the arm chain's order; empty when not given
  SceneBox table;
  std::vector<SceneBox> obstacles;
  /// Shape SPEC (io/shape_spec.hpp) as written, except that an object file's path and a mesh
  /// SPEC's PATH are resolved; empty when not given.
  std::string object;
  std::optional<SceneCamera> camera;
  std::optional<Pose> truth;  ///< ground-truth object pose, for evaluation
};

/// The `format:` value scene files carry.
inline constexpr const char* kSceneFormat = "ugrasp.scene/1";

/// Reads and validates a scene file.
Scene load_scene_file(const std::string& path);

/// Parses scene text as if it were the file `path`: `path` names the file in messages and is the
/// base of relative paths (the robot file must exist relative to it). The result's `path` is
/// `path`.
Scene parse_scene(const std::string& yaml_text, const std::string& path);

/// The text of `scene` as a scene file at `scene.path`: paths are written relative to that
/// file's directory (absolute when the two share no top-level directory), numbers in the shortest
/// form that reads back to the same double, so parse_scene(scene_yaml(s), s.path) gives back s for
/// any s parse_scene returned. Quaternions are written as stored (the parser normalises them,
/// leaving unit ones untouched).
std::string scene_yaml(const Scene& scene);

}  // namespace ugrasp::io
