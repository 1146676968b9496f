// The ICP baseline (include/ugrasp/eval/icp.hpp): from a clean, dense cloud of the visible
// surface and a start near the truth (1 cm and 8 deg, 5 mm and 30 deg off) it recovers the pose
// to sub-millimetre / sub-degree; on a sparse ball cloud, a degenerate case (every rotation about
// the centre fits), it stays near the truth from the barycentre; it starts at the barycentre, is
// deterministic, and rejects empty input.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ugrasp/core/error.hpp"
#include "ugrasp/eval/icp.hpp"
#include "ugrasp/eval/scenes.hpp"
#include "ugrasp/shape/symmetry.hpp"

namespace ugrasp::eval {
namespace {

constexpr double kIcpDeg = 3.14159265358979323846 / 180.0;

// `count` noise-free points of the surface visible from `eye`, of `shape` at `truth` (world).
std::vector<Vec3> visible_cloud(const Box& shape, const Pose& truth, const Vec3& eye, int count) {
  Rng rng(5);
  const Vec3 eye_local = truth.inverse_apply(eye);
  std::vector<Vec3> cloud;
  for (int i = 0; i < count; ++i) {
    const SurfacePoint p = sample_visible(shape, eye_local, rng);
    if (p.found) cloud.push_back(truth * p.point);
  }
  return cloud;
}

struct IcpCase {
  Box box{0.055, 0.035, 0.085};  // the bundled box
  Pose truth{Quat(Eigen::AngleAxisd(0.7, Vec3(0.2, 0.3, 1.0).normalized())), Vec3(-0.3, 0.1, -0.1)};
  Vec3 eye{-0.0564, -0.034, 0.34685};
};

Pose perturbed(const Pose& p, double metres, double degrees) {
  return Pose(
      Quat(Eigen::AngleAxisd(degrees * kIcpDeg, Vec3(1, -2, 0.5).normalized())) * p.rotation,
      p.translation + metres * Vec3(0.6, -0.8, 0.0));
}

TEST(EvalIcp, RecoversThePoseFromACleanDenseCloudStartedNearTruth) {
  const IcpCase c;
  const std::vector<Vec3> cloud = visible_cloud(c.box, c.truth, c.eye, 400);
  ASSERT_GE(cloud.size(), 390u);
  const std::vector<SurfacePoint> model = dense_model_cloud(AnyShape(c.box), 4000, 14);
  for (const auto& [metres, degrees] : {std::pair{0.01, 8.0}, std::pair{0.005, 30.0}}) {
    const Pose start = perturbed(c.truth, metres, degrees);
    const IcpResult r = register_icp(model, cloud, start);
    const double dt = (r.pose.translation - c.truth.translation).norm();
    const double dr =
        rotation_error_modulo_symmetry(r.pose.rotation, c.truth.rotation, c.box.symmetry());
    EXPECT_LT(dt, 0.001) << metres << " m, " << degrees << " deg: " << dt << " m";
    EXPECT_LT(dr, 1.0 * kIcpDeg) << metres << " m, " << degrees << " deg: " << dr / kIcpDeg
                                 << " deg";
    EXPECT_FALSE(r.too_few_correspondences);
    EXPECT_GE(r.iterations, 1);
    EXPECT_TRUE(r.converged);
    // The start itself was that far off: the registration did the work.
    EXPECT_GT((start.translation - c.truth.translation).norm(), 0.004);
  }
}

// The ball: point-to-plane steps are unbounded along the rotations about its centre (OpenCV's
// ICP jumped 0.65 m on scene 50 of seed 2014); point-to-point with a closed-form motion is not.
// Scene 50's cloud: 24 points, 2-8 mm noise, outliers; the barycentre is 10 mm from the centre.
TEST(EvalIcp, StaysNearTheTruthOnASparseBallCloud) {
  const std::vector<EvalObject> objects = load_eval_objects(
      std::string(UGRASP_DATA_DIR) + "/objects", {"box", "glue_stick", "ball", "horse"});
  for (int index : {50, 150, 2}) {  // index % 4 == 2: the ball
    const Scene s = make_scene(objects, 2014, index);
    ASSERT_EQ(s.object, 2);
    const IcpResult r = icp_pose(objects[2].shape, s.cloud);
    // Measured: scene 150, 23 points, 19.9 mm (OpenCV's ICP: 312 mm).
    EXPECT_LT((r.pose.translation - s.truth.translation).norm(), 0.03) << index;
    EXPECT_FALSE(r.too_few_correspondences);
  }
}

TEST(EvalIcp, IsDeterministicAndStartsAtTheBarycentre) {
  const IcpCase c;
  const std::vector<Vec3> cloud = visible_cloud(c.box, c.truth, c.eye, 20);
  const std::vector<SurfacePoint> model = dense_model_cloud(AnyShape(c.box), 2000, 14);
  const Pose start = barycentre_start(model, cloud);
  Vec3 bary = Vec3::Zero(), centroid = Vec3::Zero();
  for (const Vec3& p : cloud) bary += p;
  for (const SurfacePoint& p : model) centroid += p.point;
  bary /= double(cloud.size());
  centroid /= double(model.size());
  EXPECT_LT((start * centroid - bary).norm(), 1e-12);
  EXPECT_LT(Eigen::AngleAxisd(start.rotation).angle(), 1e-12);
  // The box's surface centroid is its centre, about 1 mm off with 2000 samples.
  EXPECT_LT(centroid.norm(), 0.002);

  const IcpResult a = icp_pose(AnyShape(c.box), cloud), b = icp_pose(AnyShape(c.box), cloud);
  EXPECT_EQ(a.pose.translation, b.pose.translation);
  EXPECT_EQ(a.pose.rotation.coeffs(), b.pose.rotation.coeffs());
  EXPECT_EQ(a.iterations, b.iterations);
}

TEST(EvalIcp, EmptyInputAndBadOptionsAreInputErrors) {
  const IcpCase c;
  const std::vector<SurfacePoint> model = dense_model_cloud(AnyShape(c.box), 200, 1);
  EXPECT_THROW(register_icp(model, {}, Pose()), InputError);
  EXPECT_THROW(register_icp({}, {Vec3::Zero()}, Pose()), InputError);
  IcpOptions bad;
  bad.model_points = 10;
  EXPECT_THROW(icp_pose(AnyShape(c.box), {Vec3::Zero()}, bad), InputError);
}

}  // namespace
}  // namespace ugrasp::eval
