// The paper's qualitative findings (§5.3, Fig. 2, 4, 13, 18) on synthetic clouds:
//  - a box seen from its front with most points on the front face: small position spread along
//    the viewing direction, large across the face, large orientation spread about the face
//    normal (§5.3.1);
//  - a cylinder: two symmetric clusters, one kept; its axis discarded from the orientation PCA
//    (§3.3, Fig. 4);
//  - a ball: no direction of major error (§5.3.3).
#include <gtest/gtest.h>

#include <cmath>

#include "estimate_test_util.hpp"
#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/shape/box.hpp"
#include "ugrasp/shape/cylinder.hpp"
#include "ugrasp/shape/sphere.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp::estimate {
namespace {

using testing::kEye;
constexpr double kDeg = kPi / 180.0;

// Standard deviation of a covariance along unit direction u.
double std_along(const Mat3& cov, const Vec3& u) { return std::sqrt(u.dot(cov * u)); }

// The largest standard deviation of `cov` in the plane perpendicular to u.
double max_std_across(const Mat3& cov, const Vec3& u) {
  const Vec3 a = u.unitOrthogonal(), b = u.cross(a);
  Eigen::Matrix2d c;
  c << a.dot(cov * a), a.dot(cov * b), b.dot(cov * a), b.dot(cov * b);
  return std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(c).eigenvalues()[1]);
}

// An object in front of the eyes whose object axis `front` points at the eye and whose object
// z axis is as close to world up as that allows, turned by a small random angle about `front`.
Pose facing_the_eye(const Vec3& front, Rng& rng) {
  const Vec3 position(-0.30 + rng.uniform(-0.02, 0.02), rng.uniform(-0.05, 0.05), -0.02);
  const Vec3 f = (kEye - position).normalized();  // world direction of `front`
  const Vec3 up = (Vec3::UnitZ() - Vec3::UnitZ().dot(f) * f).normalized();
  const Vec3 side = up.cross(f);
  // World frame of (front, object z, front × z) and the same in the object frame.
  Mat3 world, object;
  world << f, up, side;
  const Vec3 fo = front.normalized(), zo = Vec3::UnitZ();
  object << fo, zo, zo.cross(fo);
  const Quat spin(Eigen::AngleAxisd(rng.uniform(-0.2, 0.2), f));
  return Pose(spin * Quat(world * object.transpose()), position);
}

TEST(Qualitative, BoxSeenFromTheFront) {
  const AnyShape any = testing::load_object("box");
  const Box& box = std::get<Box>(any);
  Rng rng(41);
  for (int trial = 0; trial < 5; ++trial) {
    const Pose truth = facing_the_eye(Vec3::UnitY(), rng);  // the printed 55 x 85 mm face
    synth::SynthOptions o;
    o.points = 20;
    o.outlier_fraction = 0.1;
    o.bias.direction = Vec3::UnitY();
    o.bias.direction_strength = 4.0;  // texture on the front face: most matches land there
    o.seed = 4100 + trial;
    const auto cloud = synth::make_synthetic_cloud(box, truth, kEye, o);
    EstimateOptions opt;
    opt.series.seed = 17 + trial;
    const PoseEstimate est = estimate_pose(box, cloud.points, kEye, opt);
    const ParticleAnalysis& an = est.analysis;
    const Vec3 view = (truth.translation - kEye).normalized();
    const Vec3 normal = truth.rotation * Vec3::UnitY();  // front-face normal (world)
    const double along = std_along(an.position_covariance, view);
    const double across = max_std_across(an.position_covariance, view);
    const double about_normal = std_along(an.orientation_covariance, normal);
    const double about_other = max_std_across(an.orientation_covariance, normal);
    std::printf(
        "box trial %d: position std along view %.1f mm, across %.1f mm; orientation std "
        "about face normal %.1f deg, other %.1f deg; clusters %zu symmetric %d\n",
        trial, along * 1e3, across * 1e3, about_normal / kDeg, about_other / kDeg,
        an.clusters.size(), an.symmetric);
    // The face depth is known to better than one σ (5 mm), the position across the face at
    // least 1.5 times worse, and the rotation about the face normal is poorly known: more than
    // twice the 5° readiness limit. (A brute-force posterior of the same clouds, 400 000
    // weighted poses around the truth, gives 2.0–3.1 mm along, 6.5–11.5 mm across and 16–22°
    // about the normal: docs/estimate.md.)
    EXPECT_LT(along, 0.005) << trial;
    EXPECT_GT(across, 1.5 * along) << trial;
    EXPECT_GT(about_normal, 10 * kDeg) << trial;
  }
}

TEST(Qualitative, CylinderGivesTwoSymmetricClustersOneKept) {
  const AnyShape any = testing::load_object("glue_stick");
  const Cylinder& cyl = std::get<Cylinder>(any);
  Rng rng(43);
  for (int trial = 0; trial < 5; ++trial) {
    const Pose truth = facing_the_eye(Vec3::UnitX(), rng);  // the checker side toward the eye
    synth::SynthOptions o;
    o.points = 20;
    o.outlier_fraction = 0.1;
    o.bias.direction = Vec3::UnitX();
    o.bias.direction_strength = 3.0;
    o.seed = 4300 + trial;
    const auto cloud = synth::make_synthetic_cloud(cyl, truth, kEye, o);
    EstimateOptions opt;
    opt.series.seed = 23 + trial;
    const PoseEstimate est = estimate_pose(cyl, cloud.points, kEye, opt);
    const ParticleAnalysis& an = est.analysis;
    std::size_t significant = 0;
    for (const ParticleCluster& c : an.clusters) significant += c.weight >= 0.01;
    std::printf(
        "cylinder trial %d: %zu clusters (%zu significant), weights %.3f %.3f, "
        "symmetric %d, kept weight %.3f\n",
        trial, an.clusters.size(), significant, an.clusters[0].weight,
        an.clusters.size() > 1 ? an.clusters[1].weight : 0.0, an.symmetric, an.kept_weight);
    ASSERT_GE(an.clusters.size(), 2u) << trial;
    EXPECT_EQ(significant, 2u) << trial;
    EXPECT_TRUE(an.symmetric) << trial;
    EXPECT_EQ(an.clusters[1].symmetry_element, 1) << trial;  // Rx(pi): the flip
    EXPECT_TRUE(an.clusters[0].kept);
    EXPECT_FALSE(an.clusters[1].kept);
    EXPECT_NEAR(an.kept_weight, an.clusters[0].weight, 1e-12);
    // The flip makes the two clusters equally likely: neither takes (almost) everything.
    EXPECT_GT(an.clusters[1].weight, 0.1) << trial;
    // The discarded orientation axis is the cylinder axis.
    const Vec3 axis = an.mean.rotation * Vec3::UnitZ();
    int discarded = -1;
    for (int k = 0; k < 3; ++k)
      if (an.spread.orientation_discarded[k]) discarded = k;
    ASSERT_GE(discarded, 0);
    EXPECT_GT(std::abs(an.spread.orientation_axes.col(discarded).dot(axis)), 0.95);
  }
}

// Ball: the ratio of the largest to the smallest position standard deviation. Points spread
// over the visible cap (86° half-angle from 0.35 m) inform the centre almost isotropically; what
// anisotropy there is comes from where 9 random points fall.
TEST(Qualitative, BallShowsNoDirectionOfMajorError) {
  const AnyShape any = testing::load_object("ball");
  const Sphere& ball = std::get<Sphere>(any);
  Rng rng(47);
  for (int trial = 0; trial < 5; ++trial) {
    const Pose truth = testing::random_pose_in_front(rng);
    synth::SynthOptions o;
    o.points = 9;  // the paper's ball (Fig. 18)
    o.seed = 4700 + trial;
    const auto cloud = synth::make_synthetic_cloud(ball, truth, kEye, o);
    EstimateOptions opt;
    opt.series.seed = 29 + trial;
    const PoseEstimate est = estimate_pose(ball, cloud.points, kEye, opt);
    const Vec3& s = est.analysis.spread.position_std;
    // What the data allow: the Fisher information of the centre from the inliers' normals,
    // Σ n nᵀ / σ²; its eigenvalue ratio predicts the std ratio.
    Mat3 info = Mat3::Zero();
    for (std::size_t i = 0; i < cloud.points.size(); ++i)
      if (!cloud.is_outlier[i])
        info += cloud.surface_normals[i] * cloud.surface_normals[i].transpose();
    const Vec3 ev = Eigen::SelfAdjointEigenSolver<Mat3>(info).eigenvalues();
    const double predicted = std::sqrt(ev[2] / ev[0]);
    std::printf("ball trial %d: position std %.2f %.2f %.2f mm, ratio %.2f (Fisher %.2f)\n", trial,
                s[0] * 1e3, s[1] * 1e3, s[2] * 1e3, s[0] / s[2], predicted);
    // No direction of major error: the anisotropy stays below 3 (the Fisher prediction of these
    // very clouds reaches 2.9 with 8 random inliers) and within a factor 2 of what the data
    // predict, i.e. it comes from where the points fell, not from the method.
    EXPECT_LT(s[0] / s[2], 3.0) << trial;
    EXPECT_GT(s[0] / s[2] / predicted, 0.5) << trial;
    EXPECT_LT(s[0] / s[2] / predicted, 2.0) << trial;
  }
}

}  // namespace
}  // namespace ugrasp::estimate
