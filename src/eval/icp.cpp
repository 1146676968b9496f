// The ICP baseline (include/ugrasp/eval/icp.hpp) on OpenCV's cv::ppf_match_3d::ICP.
//
// How the library is driven (docs/eval.md "ICP"):
// - Its point-to-plane metric uses the normals of its *destination* cloud, so the destination is
//   the dense model (exact normals) and the source the observed cloud (which has none): the
//   library moves the observed cloud onto the model and the object pose is the inverse.
// - It works in CV_32F: both clouds are expressed about the observed barycentre b (a few cm),
//   where a float resolves far below a micrometre.
// - Its pyramid subsamples the source by 2^level; with 8-25 points any level above 0 keeps fewer
//   than the 6 correspondences it needs, so one level is used.
// - Within a call every step solves the linearised rotation about the call's start, so a turn of
//   tens of degrees is not finished in one call: calls are repeated from the previous result
//   until one moves the cloud by less than round_tolerance.
#include "ugrasp/eval/icp.hpp"

#include <opencv2/core.hpp>
#include <opencv2/surface_matching/icp.hpp>

#include <cmath>

#include "ugrasp/core/error.hpp"
#include "ugrasp/core/random.hpp"

namespace ugrasp::eval {

void validate(const IcpOptions& o) {
  if (!(o.model_points >= 100 && o.model_points <= 1000000))
    throw InputError("icp options", "model_points: must be in [100, 1000000]");
  if (!(o.max_rounds >= 1 && o.max_rounds <= 1000))
    throw InputError("icp options", "max_rounds: must be in [1, 1000]");
  if (!(o.round_tolerance > 0.0 && std::isfinite(o.round_tolerance)))
    throw InputError("icp options", "round_tolerance: must be > 0");
  if (!(o.rejection_scale > 0.0 && std::isfinite(o.rejection_scale)))
    throw InputError("icp options", "rejection_scale: must be > 0");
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

namespace {

Vec3 mean_of(const std::vector<Vec3>& points) {
  Vec3 sum = Vec3::Zero();
  for (const Vec3& p : points) sum += p;
  return sum / double(points.size());
}

Vec3 model_centroid(const std::vector<SurfacePoint>& model) {
  Vec3 sum = Vec3::Zero();
  for (const SurfacePoint& p : model) sum += p.point;
  return sum / double(model.size());
}

// An N x 6 CV_32F cloud (x, y, z, nx, ny, nz), the layout the library expects.
cv::Mat to_mat(const std::vector<Vec3>& points, const std::vector<Vec3>& normals) {
  cv::Mat m(int(points.size()), 6, CV_32F);
  for (int i = 0; i < m.rows; ++i) {
    float* row = m.ptr<float>(i);
    for (int k = 0; k < 3; ++k) {
      row[k] = float(points[std::size_t(i)][k]);
      row[3 + k] = float(normals[std::size_t(i)][k]);
    }
  }
  return m;
}

Pose to_pose(const cv::Matx44d& T) {
  Mat3 R;
  Vec3 t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = T(r, c);
    t[r] = T(r, 3);
  }
  return Pose(Quat(R), t);
}

}  // namespace

Pose barycentre_start(const std::vector<SurfacePoint>& model, const std::vector<Vec3>& cloud) {
  if (model.empty() || cloud.empty()) throw InputError("icp", "empty model or cloud");
  return Pose(Quat::Identity(), mean_of(cloud) - model_centroid(model));
}

IcpResult register_icp(const std::vector<SurfacePoint>& model, const std::vector<Vec3>& cloud,
                       const Pose& start, const IcpOptions& options) {
  validate(options);
  if (model.empty() || cloud.empty()) throw InputError("icp", "empty model or cloud");
  const Vec3 b = mean_of(cloud);
  // The model placed at the start, about b (destination, with its normals) ...
  std::vector<Vec3> model_points, model_normals;
  model_points.reserve(model.size());
  model_normals.reserve(model.size());
  for (const SurfacePoint& p : model) {
    model_points.push_back(start * p.point - b);
    model_normals.push_back(start.rotation * p.normal);
  }
  const cv::Mat destination = to_mat(model_points, model_normals);
  // ... and the observed cloud about b (source; its normals are not used by the metric).
  std::vector<Vec3> source_points, source_normals(cloud.size(), Vec3::UnitZ());
  source_points.reserve(cloud.size());
  for (const Vec3& p : cloud) source_points.push_back(p - b);

  cv::ppf_match_3d::ICP icp(/*iterations=*/250, /*tolerence=*/0.001f,
                            float(options.rejection_scale), /*numLevels=*/1);
  IcpResult result;
  Pose moved = Pose::identity();  // maps the source (about b) onto the placed model
  for (int round = 0; round < options.max_rounds; ++round) {
    std::vector<Vec3> current(source_points.size());
    for (std::size_t i = 0; i < current.size(); ++i) current[i] = moved * source_points[i];
    cv::Matx44d step = cv::Matx44d::eye();
    icp.registerModelToScene(to_mat(current, source_normals), destination, result.residual, step);
    ++result.rounds;
    const Pose inc = to_pose(step);
    moved = inc * moved;
    const double turn = Eigen::AngleAxisd(inc.rotation).angle();
    if (round == 0 && turn == 0.0 && inc.translation.squaredNorm() == 0.0)
      result.too_few_correspondences = true;  // the library leaves the pose at the identity
    if (turn < options.round_tolerance && inc.translation.norm() < options.round_tolerance) {
      result.converged = true;
      break;
    }
  }
  // world x -> model frame: start^-1 (T(b) moved T(-b) x), so the object pose is its inverse.
  const Pose to_b(Quat::Identity(), b), from_b(Quat::Identity(), -b);
  result.pose = (start.inverse() * to_b * moved * from_b).inverse();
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
