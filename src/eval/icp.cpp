// The ICP baseline (include/ugrasp/eval/icp.hpp): point-to-point ICP on the dense model cloud,
// each step's rigid motion by Eigen::umeyama (the SVD solution PCL's
// TransformationEstimationSVD computes).
#include "ugrasp/eval/icp.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "ugrasp/core/error.hpp"
#include "ugrasp/core/random.hpp"

namespace ugrasp::eval {

void validate(const IcpOptions& o) {
  if (!(o.model_points >= 100 && o.model_points <= 1000000))
    throw InputError("icp options", "model_points: must be in [100, 1000000]");
  if (!(o.max_iterations >= 1 && o.max_iterations <= 10000))
    throw InputError("icp options", "max_iterations: must be in [1, 10000]");
  if (!(o.tolerance > 0.0 && std::isfinite(o.tolerance)))
    throw InputError("icp options", "tolerance: must be > 0");
  if (!(o.max_correspondence_distance > 0.0 && std::isfinite(o.max_correspondence_distance)))
    throw InputError("icp options", "max_correspondence_distance: must be > 0");
}

std::vector<SurfacePoint> dense_model_cloud(const AnyShape& shape, int count, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<SurfacePoint> out;
  out.reserve(std::size_t(std::max(count, 0)));
  std::visit(
      [&](const auto& s) {
        for (int i = 0; i < count; ++i) out.push_back(s.sample_surface(rng));
      },
      shape);
  return out;
}

Pose barycentre_start(const std::vector<SurfacePoint>& model, const std::vector<Vec3>& cloud) {
  if (model.empty() || cloud.empty()) throw InputError("icp", "empty model or cloud");
  Vec3 barycentre = Vec3::Zero(), centroid = Vec3::Zero();
  for (const Vec3& p : cloud) barycentre += p;
  for (const SurfacePoint& p : model) centroid += p.point;
  return Pose(Quat::Identity(),
              barycentre / double(cloud.size()) - centroid / double(model.size()));
}

IcpResult register_icp(const std::vector<SurfacePoint>& model, const std::vector<Vec3>& cloud,
                       const Pose& start, const IcpOptions& options) {
  validate(options);
  if (model.empty() || cloud.empty()) throw InputError("icp", "empty model or cloud");
  const double max_d2 = options.max_correspondence_distance * options.max_correspondence_distance;
  IcpResult result;
  result.pose = start;
  Eigen::Matrix3Xd model_side(3, cloud.size()), cloud_side(3, cloud.size());
  for (int it = 0; it < options.max_iterations; ++it) {
    // Correspondences: each observed point, in the model's frame, with its nearest model point.
    int pairs = 0;
    double sum_d2 = 0.0;
    for (const Vec3& y : cloud) {
      const Vec3 q = result.pose.inverse_apply(y);
      double best = std::numeric_limits<double>::infinity();
      const Vec3* nearest = nullptr;
      for (const SurfacePoint& m : model) {
        const double d2 = (m.point - q).squaredNorm();
        if (d2 < best) {
          best = d2;
          nearest = &m.point;
        }
      }
      if (best > max_d2) continue;
      model_side.col(pairs) = *nearest;
      cloud_side.col(pairs) = y;
      ++pairs;
      sum_d2 += best;
    }
    result.correspondences = pairs;
    result.fitness = pairs ? sum_d2 / pairs : 0.0;
    if (pairs < 3) {  // the motion is not determined
      result.too_few_correspondences = true;
      break;
    }
    // The rigid motion taking the model points onto their partners in the least-squares sense
    // (Umeyama 1991, without scaling): directly the new object pose.
    const Eigen::Matrix4d T =
        Eigen::umeyama(model_side.leftCols(pairs), cloud_side.leftCols(pairs), false);
    const Pose next(Quat(Mat3(T.topLeftCorner<3, 3>())), Vec3(T.topRightCorner<3, 1>()));
    ++result.iterations;
    const double moved = (next.translation - result.pose.translation).norm();
    const double turned = result.pose.rotation.angularDistance(next.rotation);
    result.pose = next;
    if (moved < options.tolerance && turned < options.tolerance) {
      result.converged = true;
      break;
    }
  }
  return result;
}

IcpResult icp_pose(const AnyShape& shape, const std::vector<Vec3>& cloud,
                   const IcpOptions& options) {
  validate(options);
  const std::vector<SurfacePoint> model =
      dense_model_cloud(shape, options.model_points, options.model_seed);
  return register_icp(model, cloud, barycentre_start(model, cloud), options);
}

}  // namespace ugrasp::eval
