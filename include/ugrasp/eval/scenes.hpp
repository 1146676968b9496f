// Seeded evaluation scenes (paper §5.2, §5.5): one of the bundled objects at rest on the table in
// the iCub's right-arm workspace, seen from the left eye as a sparse, noisy cloud with outliers
// made by synth::make_synthetic_cloud (8-25 points, σ 2-8 mm, 0-15 % outliers: the paper's
// clouds, §5.3). Scene `index` of `seed` uses only Rng(seed).stream(index), so a scene is fully
// determined by (objects, seed, index, options) and any subset of indices (a shard) can be made
// on its own, in any order. The true pose is for the cloud generator and the final check only.
//
// Thread-safety: make_scene only reads its arguments; it may run concurrently. Lifetime: the
// returned Scene is a value; EvalObject holds its shape by value.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/grasp/grasp_simulation.hpp"
#include "ugrasp/io/object_file.hpp"
#include "ugrasp/shape/any_shape.hpp"

namespace ugrasp::eval {

/// The objects the generator knows how to rest on the table (data/objects/<name>.yaml).
inline const std::vector<std::string>& known_objects() {
  static const std::vector<std::string> names = {"box", "glue_stick", "ball", "horse"};
  return names;
}

struct EvalObject {
  std::string name;          ///< one of known_objects()
  AnyShape shape;            ///< in its own frame
  io::TextureHints texture;  ///< the object file's print, for rendered (stereo) scenes
};

/// Loads `names` from `objects_dir`/<name>.yaml. InputError("--objects", ...) names an unknown
/// object; the object file's own errors name the file.
std::vector<EvalObject> load_eval_objects(const std::string& objects_dir,
                                          const std::vector<std::string>& names);

/// The fixed world, in the iCub root frame (x backward, y right, z up).
struct Workspace {
  /// The table: 0.6 x 1.2 x 0.03 m centred at (-0.45, 0, -0.165), top at z = -0.15 (the
  /// bundled scenes' table, data/scenes/box_front.yaml).
  grasp::EnvironmentBox table{"table", Pose(Quat::Identity(), Vec3(-0.45, 0.0, -0.165)),
                              Vec3(0.6, 1.2, 0.03)};
  /// The iCub v2 left eye centre at q = 0 (iKin iCubEye: (-0.0564, ±0.034, 0.34685) m).
  Vec3 left_eye{-0.0564, -0.034, 0.34685};
  /// Uniform head motion per axis added to the eye, metres, in [0, 0.05]. 0.01.
  double eye_jitter = 0.01;
  /// Object centre's x and y ranges on the table (m): in front of the robot and to its right,
  /// where the right arm reaches (docs/grasp_eval.md).
  double x_min = -0.36, x_max = -0.24, y_min = 0.0, y_max = 0.2;
  /// The arm's IK start: torso 0; shoulder -0.52, 0.52, 0; elbow 0.79 (box_front.yaml).
  std::vector<double> start_joints = {0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0};

  double table_top() const { return table.pose.translation.z() + 0.5 * table.size.z(); }
};

/// The cloud ranges, each drawn uniformly per scene (paper §5.3: 8-25 points; σ around the
/// 5 mm of Eq. (11); outliers from mismatched stereo features).
struct CloudRanges {
  int points_min = 8, points_max = 25;          ///< in [3, 10000], min <= max
  double sigma_min = 0.002, sigma_max = 0.008;  ///< metres, in [0, 0.05]
  double outlier_max = 0.15;                    ///< fraction in [0, 0.5]
};

struct SceneOptions {
  Workspace workspace;
  CloudRanges clouds;
};

struct Scene {
  std::uint64_t seed = 0;
  int index = 0;
  int object = 0;    ///< into the objects given to make_scene: index % count
  std::string rest;  ///< which side is down ("+x face", "side", "hooves", ...)
  Pose truth;        ///< the object's true pose
  Vec3 viewpoint = Vec3::Zero();
  std::vector<Vec3> cloud;
  int points = 0;      ///< measurements in the cloud
  double sigma = 0.0;  ///< noise standard deviation (m)
  double outlier_fraction = 0.0;
  int outliers = 0;  ///< outliers in the cloud
  /// Set by make_stereo_scene (stereo_scene.hpp): the cloud is the perception chain's on a
  /// rendered pair; points is its size, sigma, outlier_fraction and outliers are 0 (not drawn).
  bool stereo = false;
  /// Stereo only: median distance of the cloud's points to the true surface (m); 0 when empty.
  double cloud_median_distance = 0.0;
  double cloud_seconds = 0.0;  ///< stereo only: wall time of rendering and the chain
};

/// A stable resting side of a known object: the outward normal (object frame) that faces down
/// and its name. `pick` in [0, 6): box: face pick (+x, -x, +y, -y, +z, -z); glue stick: its side
/// for even picks, else a cap; horse: its hooves (the file's -z); ball: -z (any side).
struct RestingSide {
  Vec3 down;
  std::string name;
};
RestingSide resting_side(const std::string& object, std::uint64_t pick);

/// Resting on the side whose outward normal is `down`, turned by `yaw` about the world z, the
/// centre at (x, y) and support(shape, down) above `table_top`, so that the side touches it.
Pose resting_pose(const AnyShape& shape, const Vec3& down, double yaw, double x, double y,
                  double table_top);

/// Scene `index` of `seed`: object objects[index % size], placement, resting side and yaw
/// uniform, the cloud's size, σ and outlier fraction uniform in `options.clouds`.
Scene make_scene(const std::vector<EvalObject>& objects, std::uint64_t seed, int index,
                 const SceneOptions& options = {});

/// Throws InputError("options", ...) for a field out of its documented range.
void validate(const SceneOptions& options);

}  // namespace ugrasp::eval
