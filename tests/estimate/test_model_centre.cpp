// Poses sampled about the model's centre and reported in its frame (centred_shape.hpp), and the
// mode summary of the particle set (ModeSummary, particles.json "modes").
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <variant>

#include "estimate_test_util.hpp"
#include "ugrasp/estimate/centred_shape.hpp"
#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/estimate/particles_file.hpp"
#include "ugrasp/shape/box.hpp"
#include "ugrasp/shape/cylinder.hpp"
#include "ugrasp/shape/sphere.hpp"
#include "ugrasp/shape/symmetry.hpp"
#include "ugrasp/shape/triangle_mesh.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp::estimate {
namespace {

using testing::kEye;
constexpr double kCentreDeg = kPi / 180.0;

TEST(ModelCentre, FrameConversionComposesWithTheOffset) {
  Rng rng(5);
  const Vec3 c(0.25, -0.1, 0.05);
  for (int k = 0; k < 20; ++k) {
    const Pose x_centre(rng.rotation(), Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 0.3));
    const Pose x_model = centre_to_model(x_centre, c);
    // X_model = X_centre · T(−c): a model point p sits at p − c in the centre frame.
    const Pose by_product = x_centre * Pose(Quat::Identity(), -c);
    EXPECT_LT((x_model.translation - by_product.translation).norm(), 1e-15);
    const Vec3 p(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
    EXPECT_LT((x_model * p - x_centre * (p - c)).norm(), 1e-14);
    const Pose back = model_to_centre(x_model, c);
    EXPECT_LT((back.translation - x_centre.translation).norm(), 1e-14);
    EXPECT_LT((back.rotation.coeffs() - x_centre.rotation.coeffs()).norm(), 1e-15);
  }
}

// The covariance conversion J Σ Jᵀ against the empirical covariance of the same particles'
// model-frame poses (2° orientation spread, 28 cm lever arm: first order holds to ~1 %).
TEST(ModelCentre, CovarianceFollowsThePoseToTheModelFrame) {
  const Vec3 c(0.25, -0.1, 0.05);
  Rng rng(21);
  const Pose mean_centre(rng.rotation(), Vec3(-0.35, 0.05, 0.1));
  const int n = 20000;
  std::vector<Vec6> dev_centre(n), dev_model(n);
  const Pose mean_model = centre_to_model(mean_centre, c);
  for (int k = 0; k < n; ++k) {
    const Vec3 w(rng.normal() * 0.035, rng.normal() * 0.02, rng.normal() * 0.01);
    const Vec3 dt(rng.normal() * 0.002, rng.normal() * 0.004, rng.normal() * 0.001);
    const Pose x(exp_so3(w) * mean_centre.rotation, mean_centre.translation + dt);
    dev_centre[k] << dt, w;
    dev_model[k] << centre_to_model(x, c).translation - mean_model.translation, w;
  }
  auto covariance = [&](const std::vector<Vec6>& d) {
    Vec6 m = Vec6::Zero();
    for (const Vec6& v : d) m += v / n;
    Mat6 cov = Mat6::Zero();
    for (const Vec6& v : d) cov += (v - m) * (v - m).transpose() / n;
    return cov;
  };
  PoseEstimate est;
  est.analysis.mean = mean_centre;
  est.analysis.covariance = covariance(dev_centre);
  est.analysis.position_covariance = est.analysis.covariance.topLeftCorner<3, 3>();
  detail::centre_to_model_frame(est, c);
  const Mat6 empirical = covariance(dev_model);
  std::printf("covariance J S J^T vs empirical: relative difference %.2e\n",
              (est.analysis.covariance - empirical).norm() / empirical.norm());
  EXPECT_LT((est.analysis.mean.translation - mean_model.translation).norm(), 1e-15);
  EXPECT_LT((est.analysis.covariance - empirical).norm(), 0.01 * empirical.norm());
  const Mat3 position_block = est.analysis.covariance.topLeftCorner<3, 3>();
  EXPECT_EQ(est.analysis.position_covariance, position_block);
  // The lever arm dominates the model origin's spread: far above the centre's 4 mm.
  EXPECT_GT(std::sqrt(est.analysis.position_covariance.trace()), 0.008);
}

TEST(ModelCentre, CentredPrimitivesAndSymmetricCentres) {
  // Primitives are centred on their origin: c = 0 exactly, so estimate_pose uses them as they
  // are (bit-identical results).
  EXPECT_EQ(model_centre(Box(Vec3(0.055, 0.035, 0.085))), Vec3::Zero());
  EXPECT_EQ(model_centre(Cylinder(0.03, 0.1)), Vec3::Zero());
  EXPECT_EQ(model_centre(Sphere(0.04)), Vec3::Zero());
  const Vec3 off(0.1, 0.2, 0.3);
  Symmetry axis_only;
  axis_only.axis = Vec3::UnitZ();
  EXPECT_LT((symmetric_centre(off, axis_only) - Vec3(0, 0, 0.3)).norm(), 1e-15);
  Symmetry half_turn;  // {I, Rz(π)}: the fixed set is the z axis
  half_turn.rotations.push_back(Quat(Eigen::AngleAxisd(kPi, Vec3::UnitZ())));
  EXPECT_LT((symmetric_centre(off, half_turn) - Vec3(0, 0, 0.3)).norm(), 1e-15);
  Symmetry ball;
  ball.isotropic = true;
  EXPECT_EQ(symmetric_centre(off, ball), Vec3::Zero());
  Symmetry none;
  EXPECT_EQ(symmetric_centre(off, none), off);
}

TriangleMesh horse_mesh() { return std::get<TriangleMesh>(testing::load_object("horse")); }

TriangleMesh offset_mesh(const TriangleMesh& mesh, const Vec3& offset) {
  std::vector<Vec3> v = mesh.vertices();
  for (Vec3& p : v) p += offset;
  return TriangleMesh(v, mesh.triangles(), "horse + offset");
}

TEST(ModelCentre, CentredShapeAnswersTheShiftedQueries) {
  const TriangleMesh mesh = horse_mesh();
  const Vec3 offset(0.25, -0.1, 0.05);
  const TriangleMesh moved = offset_mesh(mesh, offset);
  const Vec3 c = model_centre(moved);
  EXPECT_LT((c - offset).norm(), 1e-12);
  const CentredShape<TriangleMesh> centred(moved, c);
  EXPECT_LT(centred.bounding_radius(), 0.06);  // about the centre, not 27 cm from the origin
  EXPECT_GE(centred.bounding_radius(), mesh.bounding_radius() - 1e-12);
  Rng rng(9);
  for (int k = 0; k < 200; ++k) {
    const Vec3 q(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
    const SurfacePoint a = mesh.closest_visible(q, kEye);
    const SurfacePoint b = centred.closest_visible(q, kEye);
    ASSERT_EQ(a.found, b.found);
    EXPECT_LT((a.point - b.point).norm(), 1e-12);
  }
}

// The horse and the same horse with its vertices moved by (0.25, −0.1, 0.05) m (a scan in the
// scanner's frame), estimated from the same clouds: the truth of the moved model is
// X · T(−offset). Errors are compared at the object (the moved model's pose moved back by the
// offset): in the moved model's own frame a rotation error of θ moves its origin, 28 cm away,
// by 2·0.28·sin(θ/2). The old path (the Scaling Series on the moved model's own frame, what
// estimate_pose ran before it sampled about the centre) is run for comparison: V_0, a 17 cm
// ball about the cloud's barycentre, does not contain the moved model's origin.
TEST(ModelCentre, OffsetHorseGivesTheSamePoseUpToTheOffset) {
  const TriangleMesh mesh = horse_mesh();
  const Vec3 offset(0.25, -0.1, 0.05);
  const TriangleMesh moved = offset_mesh(mesh, offset);
  Rng rng(31);
  for (int trial = 0; trial < 3; ++trial) {
    const Pose truth = testing::random_pose_in_front(rng);
    synth::SynthOptions so;
    so.points = 60;
    so.sigma = 0.002;
    so.seed = 700 + trial;
    const auto cloud = synth::make_synthetic_cloud(mesh, truth, kEye, so);
    EstimateOptions opt;
    opt.likelihood.noise.sigma = 0.002;
    opt.series.seed = 3 + trial;
    const PoseEstimate a = estimate_pose(mesh, cloud.points, kEye, opt);
    const PoseEstimate b = estimate_pose(moved, cloud.points, kEye, opt);
    const Pose truth_moved = centre_to_model(truth, offset);
    const Pose b_best_at_object = model_to_centre(b.series.best.pose, offset);
    const double pa = (a.series.best.pose.translation - truth.translation).norm();
    const double ra = rotation_angle(a.series.best.pose.rotation, truth.rotation);
    const double pb = (b_best_at_object.translation - truth.translation).norm();
    const double rb = rotation_angle(b.series.best.pose.rotation, truth_moved.rotation);
    const double pb_model = (b.series.best.pose.translation - truth_moved.translation).norm();
    // The old path on the moved model's frame.
    const PointCloudLikelihood<TriangleMesh> old_likelihood(moved, cloud.points, kEye,
                                                            opt.likelihood);
    ScalingSeriesParams old_params = opt.series;
    const ScalingSeriesResult old = scaling_series(old_likelihood, old_params);
    const Pose old_at_object = model_to_centre(old.best.pose, offset);
    const double p_old = (old_at_object.translation - truth.translation).norm();
    const double r_old = rotation_angle(old.best.pose.rotation, truth.rotation);
    std::printf(
        "horse trial %d: best %.1f mm / %.1f deg; offset model %.1f mm / %.1f deg at the "
        "object (%.1f mm at its origin), %.2g mm from the horse's; old path %.1f mm / %.1f deg; "
        "modes %zu + %zu rest\n",
        trial, pa * 1e3, ra / kCentreDeg, pb * 1e3, rb / kCentreDeg, pb_model * 1e3,
        (b_best_at_object.translation - a.series.best.pose.translation).norm() * 1e3, p_old * 1e3,
        r_old / kCentreDeg, b.analysis.summary.modes.size(), b.analysis.summary.rest_clusters);
    // The same pose up to the offset (the moved mesh, re-centred, answers the same queries up
    // to rounding: measured 2e-18 to 2e-17 m apart).
    EXPECT_LT((b_best_at_object.translation - a.series.best.pose.translation).norm(), 1e-9)
        << trial;
    EXPECT_LT((b.series.best.pose.rotation.coeffs() - a.series.best.pose.rotation.coeffs()).norm(),
              1e-9)
        << trial;
    EXPECT_LT((b.model_centre - offset).norm(), 1e-12);
    EXPECT_EQ(a.model_centre, Vec3::Zero());
    EXPECT_LT(pa, 0.01) << trial;
    EXPECT_LT(ra, 10 * kCentreDeg) << trial;
    EXPECT_LT(pb, 0.01) << trial;
    EXPECT_LT(rb, 10 * kCentreDeg) << trial;
    // In the moved model's frame: its origin within the lever arm of that rotation error.
    EXPECT_LT(pb_model, 0.01 + 2.0 * offset.norm() * std::sin(0.5 * rb)) << trial;
    // The mean and the spread are the object's, not inflated by the 28 cm lever arm.
    EXPECT_LT((model_to_centre(b.analysis.mean, offset).translation - truth.translation).norm(),
              0.02)
        << trial;
    EXPECT_LT(b.analysis.summary.modes.front().position_std[0], 0.02) << trial;
    EXPECT_LT(b.analysis.readiness.position_std, 0.02) << trial;
  }
}

TEST(ModeSummary, HeaviestClustersHoldTheWeightAndTheRestIsSummed) {
  const Box box(Vec3(0.055, 0.035, 0.085));
  Rng rng(77);
  const Pose truth = testing::random_pose_in_front(rng);
  synth::SynthOptions so;
  so.points = 12;
  so.outlier_fraction = 0.1;
  so.seed = 12;
  const auto cloud = synth::make_synthetic_cloud(box, truth, kEye, so);
  EstimateOptions opt;
  opt.series.seed = 2;
  const PoseEstimate est = estimate_pose(box, cloud.points, kEye, opt);
  const ParticleAnalysis& an = est.analysis;
  const ModeSummary& s = an.summary;
  std::printf(
      "box: %zu particles, %zu clusters; summary lists %zu (%.4f), rest %zu clusters "
      "%zu particles %.2e\n",
      est.series.particles.size(), an.clusters.size(), s.modes.size(), 1.0 - s.rest_weight,
      s.rest_clusters, s.rest_particles, s.rest_weight);
  ASSERT_FALSE(s.modes.empty());
  EXPECT_LE(s.modes.size(), 10u);
  double listed = 0.0;
  std::size_t listed_particles = 0;
  for (std::size_t k = 0; k < s.modes.size(); ++k) {
    const SummaryMode& m = s.modes[k];
    EXPECT_EQ(m.cluster, k);
    EXPECT_EQ(m.weight, an.clusters[k].weight);
    EXPECT_EQ(m.size, an.clusters[k].size);
    EXPECT_LT((m.mean.translation - an.clusters[k].mean.translation).norm(), 1e-15);
    if (k > 0) {
      EXPECT_LE(m.weight, s.modes[k - 1].weight);
    }
    EXPECT_GE(m.position_std[0], m.position_std[1]);
    EXPECT_GE(m.position_std[1], m.position_std[2]);
    EXPECT_LT(m.position_std[0], 0.05);
    listed += m.weight;
    listed_particles += m.size;
  }
  // Either 99 % is listed, or the list is full.
  EXPECT_TRUE(listed >= 0.99 || s.modes.size() == 10u);
  EXPECT_NEAR(listed + s.rest_weight, 1.0, 1e-9);
  EXPECT_EQ(s.modes.size() + s.rest_clusters, an.clusters.size());
  EXPECT_EQ(listed_particles + s.rest_particles, est.series.particles.size());
  // The heaviest mode alone when only it is asked for.
  const ModeSummary one = summarize_modes(est.series.particles, an, box.symmetry(), 0.99, 1);
  ASSERT_EQ(one.modes.size(), 1u);
  EXPECT_EQ(one.rest_clusters, an.clusters.size() - 1);

  // particles.json carries it as "modes" and its reader still accepts the file.
  ParticlesFileContext ctx;
  ctx.shape = "box:0.055,0.035,0.085";
  ctx.shape_description = ctx.shape;
  ctx.cloud = "cloud.ply";
  ctx.viewpoint = kEye;
  ctx.options = opt;
  const std::string text = particles_json(est, ctx);
  const nlohmann::json j = nlohmann::json::parse(text);
  ASSERT_TRUE(j.contains("modes"));
  EXPECT_EQ(j["modes"]["listed"].size(), s.modes.size());
  EXPECT_EQ(j["modes"]["rest"]["clusters"].get<std::size_t>(), s.rest_clusters);
  EXPECT_EQ(j["modes"]["listed"][0]["weight"].get<double>(), s.modes[0].weight);
  EXPECT_EQ(j["clusters"].size(), an.clusters.size());  // the full labelling stays
  const ParticleFile back = parse_particles_json(text, "particles.json");
  ASSERT_EQ(back.particles.size(), est.series.particles.size());
  EXPECT_EQ(back.particles[0].weight, est.series.particles[0].weight);
  EXPECT_EQ(back.clusters.size(), an.clusters.size());
}

}  // namespace
}  // namespace ugrasp::estimate
