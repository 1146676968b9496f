// The paper's single-estimate ICP baseline (§5.2): the object model as a dense surface point
// cloud, registered to the observed cloud by ICP started at the cloud's barycentre with the
// identity orientation; the grasp is then chosen at the ICP pose alone. The registration is
// point-to-point ICP as PCL's IterativeClosestPoint runs it (nearest model point per observed
// point, pairs beyond a maximum distance dropped, the rigid motion of each step in closed form,
// Eigen::umeyama). Why not OpenCV's ICP: docs/eval.md "ICP".
//
// Determinism: the model cloud is drawn from a fixed seed, the nearest-point search is exhaustive
// (ties to the lower index) and nothing else is random, so a result depends only on the shape,
// the cloud and the options.
// Thread-safety: all functions are reentrant. Lifetime: values only.
#pragma once

#include <cstdint>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/shape/any_shape.hpp"

namespace ugrasp::eval {

struct IcpOptions {
  /// Surface points of the dense model cloud, in [100, 10^6]: 2000 puts a point about every
  /// 3 mm on the box (0.019 m^2), below the clouds' 2-8 mm noise.
  int model_points = 2000;
  /// Seed of the model cloud's area-uniform surface samples.
  std::uint64_t model_seed = 14;
  /// Iterations (correspondences, then the motion), in [1, 10000] ...
  int max_iterations = 100;
  /// ... until one moves the model by less than this (m, and rad for the rotation), > 0.
  double tolerance = 1e-6;
  /// Pairs farther apart than this are not used (m, > 0): PCL's max correspondence distance.
  /// 5 cm, more than the objects' half sizes, so from the barycentre start every point on the
  /// object has a partner and only far outliers are dropped.
  double max_correspondence_distance = 0.05;
};

/// Throws InputError("icp options", ...) for a field out of its documented range.
void validate(const IcpOptions& options);

/// `count` area-uniform surface points of `shape` (its own frame) with their outward normals,
/// from Rng(seed): the dense model cloud.
std::vector<SurfacePoint> dense_model_cloud(const AnyShape& shape, int count, std::uint64_t seed);

/// The start of §5.2: identity orientation, the model cloud's centroid on the observed cloud's
/// barycentre. `model` non-empty, `cloud` non-empty.
Pose barycentre_start(const std::vector<SurfacePoint>& model, const std::vector<Vec3>& cloud);

struct IcpResult {
  Pose pose;               ///< the object's pose (model frame to world) after registration
  int iterations = 0;      ///< iterations made
  bool converged = false;  ///< the last iteration moved the model by less than the tolerance
  /// Fewer than 3 pairs within the maximum distance at some iteration: the pose is left where it
  /// was (at the start if it happened first).
  bool too_few_correspondences = false;
  int correspondences = 0;  ///< pairs used by the last iteration
  double fitness = 0.0;     ///< mean squared pair distance at the result (PCL's fitness score)
};

/// Registers the dense `model` cloud (object frame) to the observed `cloud` (world), starting
/// from the object pose `start`. InputError("icp", ...) for an empty model or cloud.
IcpResult register_icp(const std::vector<SurfacePoint>& model, const std::vector<Vec3>& cloud,
                       const Pose& start, const IcpOptions& options = {});

/// The baseline as the evaluation runs it: dense_model_cloud, barycentre_start, register_icp.
IcpResult icp_pose(const AnyShape& shape, const std::vector<Vec3>& cloud,
                   const IcpOptions& options = {});

}  // namespace ugrasp::eval
