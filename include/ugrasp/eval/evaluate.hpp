// One evaluation scene end to end (paper §5.2, §5.5): estimate the pose distribution from the
// scene's cloud (§3, default options), plan grasps with each method (grasp_planner.hpp) --
// robust: Eq. (7) over K representatives of the particle set; best-particle: the best grasp at
// the best particle, a single-estimate method, on the same candidates; icp: the best grasp at
// the pose ICP registers from the cloud's barycentre (icp.hpp), the paper's other single
// estimate -- and execute each method's top grasp at the TRUE pose with the grasp simulation
// (Eq. 8, GraspSimulator, the one `ugrasp grasp-check` runs). Also measured: the pose errors of
// the best particle and of ICP (rotation modulo the object's symmetry, shape/symmetry.hpp) and
// whether the particle set covers the truth (some particle within coverage_translation and
// coverage_rotation of it).
//
// Determinism: every field of SceneRow except the *_seconds ones depends only on the scene and
// the options, not on the thread count (estimate_pose and plan_grasps guarantee it).
// Thread-safety: evaluate_scene may run concurrently on one EvalContext (read only). Lifetime:
// EvalContext points at the robot model, which must outlive it.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "ugrasp/eval/icp.hpp"
#include "ugrasp/eval/scenes.hpp"
#include "ugrasp/robot/model.hpp"

namespace ugrasp::eval {

/// The methods compared, in the order of SceneRow::methods: "robust", "best-particle", "icp".
inline constexpr int kMethodCount = 3;
inline constexpr int kRobust = 0, kBestParticle = 1, kIcp = 2;
inline constexpr std::array<const char*, kMethodCount> kMethodNames = {"robust", "best-particle",
                                                                       "icp"};

struct EvalOptions {
  /// K, the representatives of Eq. (7), in [1, 100000]. 100: the score error from the reduction
  /// has std <= 0.5/sqrt(K) = 0.05; the planner's default 200 (<= 0.035) doubles the robust
  /// plans, most of the run time (docs/grasp_eval.md "Why K = 100").
  int representatives = 100;
  /// Worker threads of the estimate and the planner, 0 = all cores. Does not change results.
  unsigned threads = 0;
  /// Truth coverage: some particle within this translation (m, > 0) ... 1 cm,
  double coverage_translation = 0.01;
  /// ... and this rotation modulo symmetry (rad, > 0) of the truth: 10 degrees.
  double coverage_rotation = 10.0 * 3.14159265358979323846 / 180.0;
  /// Clouds from rendered stereo pairs through the perception chain (stereo_scene.hpp) instead of
  /// synth; the point count, noise and outlier draws then do not apply.
  bool stereo = false;
  /// The ICP baseline's settings (not recorded in the run's parameters: fixed by the build).
  IcpOptions icp;
};

/// The world, robot and objects every scene shares.
struct EvalContext {
  const robot::RobotModel* robot = nullptr;  ///< must have arm_chain and hand (with a grasp block)
  std::string arm_chain = "right_arm";
  std::string hand = "right_hand";
  std::vector<EvalObject> objects;
  SceneOptions scenes;
};

/// One method's chosen grasp, executed at the true pose.
struct MethodOutcome {
  bool has_grasp = false;  ///< some candidate was scored (a scene without one is a failure)
  bool success = false;    ///< the top grasp succeeds at the true pose (Eq. 8)
  double score = 0.0;      ///< its score in this method (Eq. 7, or 0/1 at the single estimate)
  std::string failed;      ///< the first test it fails at the truth ("none" on success or no grasp)
  std::string direction;   ///< its approach direction's name
  double plan_seconds = 0.0;
};

struct SceneRow {
  int index = 0;
  std::string object, rest;
  int points = 0, outliers = 0;
  double sigma = 0.0, outlier_fraction = 0.0;
  /// Stereo: the cloud's median distance to the true surface (m), and whether it had fewer than
  /// kMinStereoPoints points, in which case nothing was estimated or planned (no grasp).
  double cloud_median_distance = 0.0;
  bool too_few_points = false;
  int particles = 0;                   ///< size of the particle set
  double translation_error = 0.0;      ///< best particle vs truth (m)
  double rotation_error = 0.0;         ///< best particle vs truth, modulo symmetry (rad)
  bool covered = false;                ///< some particle within the coverage thresholds
  int scored = 0;                      ///< reachable, collision-free candidates (robust's)
  double icp_translation_error = 0.0;  ///< ICP's pose vs truth (m)
  double icp_rotation_error = 0.0;     ///< ICP's pose vs truth, modulo symmetry (rad)
  int icp_iterations = 0;              ///< ICP iterations made (icp.hpp)
  std::array<MethodOutcome, kMethodCount> methods;
  double cloud_seconds = 0.0;  ///< stereo: rendering and the perception chain
  double estimate_seconds = 0.0;
  double check_seconds = 0.0;  ///< the simulations at the true pose
  double icp_seconds = 0.0;    ///< the ICP registration (its plan: methods[kIcp].plan_seconds)
};

/// Throws InputError naming the option for a field of `options` out of range.
void validate(const EvalOptions& options);

/// Scene `index` of `seed`: make_scene, or make_stereo_scene with options.stereo (the render
/// using options.threads).
Scene make_eval_scene(const EvalContext& context, std::uint64_t seed, int index,
                      const EvalOptions& options = {});

/// Evaluates `scene` (made by make_eval_scene, make_scene or make_stereo_scene with
/// context.objects). A stereo scene with fewer than kMinStereoPoints points gives a row with
/// too_few_points set and neither method's grasp.
SceneRow evaluate_scene(const EvalContext& context, const Scene& scene,
                        const EvalOptions& options = {});

}  // namespace ugrasp::eval
