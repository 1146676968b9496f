// The paper's single-estimate ICP baseline (§5.2): the object model as a dense surface point
// cloud, registered to the observed cloud by ICP started at the cloud's barycentre with the
// identity orientation; the grasp is then chosen at the ICP pose alone. The registration is
// OpenCV's point-to-plane ICP (cv::ppf_match_3d::ICP, opencv_contrib's surface_matching), kept
// out of this header. Why that library, and how it is driven: docs/eval.md "ICP".
//
// Determinism: the model cloud is drawn from a fixed seed and the registration has no random
// step, so a result depends only on the shape, the cloud and the options.
// Thread-safety: all functions are reentrant. Lifetime: values only.
#pragma once

#include <cstdint>
#include <vector>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/shape/any_shape.hpp"

namespace ugrasp::eval {

struct IcpOptions {
  /// Surface points of the dense model cloud, in [100, 10^6]: 2000 puts a point about every
  /// 2 mm on the box (0.019 m^2), below the clouds' 2-8 mm noise.
  int model_points = 2000;
  /// Seed of the model cloud's area-uniform surface samples.
  std::uint64_t model_seed = 14;
  /// Calls of the library ICP, each restarted from the previous result (its point-to-plane
  /// step linearises the rotation about the call's start, so one call does not finish a large
  /// turn), in [1, 1000] ...
  int max_rounds = 30;
  /// ... until one moves the model by less than this (m, and rad for the rotation), > 0.
  double round_tolerance = 1e-6;
  /// The library's outlier rejection: correspondences beyond median + this × 1.48 × MAD of
  /// the distances are dropped each iteration (its default 2.5), > 0.
  double rejection_scale = 2.5;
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
  int rounds = 0;          ///< library calls made
  bool converged = false;  ///< the last call moved the model by less than round_tolerance
  /// The library reported fewer than 6 distinct correspondences in the first call (it then
  /// leaves the pose unchanged): the result is the start.
  bool too_few_correspondences = false;
  double residual = 0.0;  ///< the library's residual of the last call (its scaled units)
};

/// Registers the dense `model` cloud (object frame) to the observed `cloud` (world), starting
/// from the object pose `start`. InputError("icp", ...) for an empty model or cloud.
IcpResult register_icp(const std::vector<SurfacePoint>& model, const std::vector<Vec3>& cloud,
                       const Pose& start, const IcpOptions& options = {});

/// The baseline as the evaluation runs it: dense_model_cloud, barycentre_start, register_icp.
IcpResult icp_pose(const AnyShape& shape, const std::vector<Vec3>& cloud,
                   const IcpOptions& options = {});

}  // namespace ugrasp::eval
