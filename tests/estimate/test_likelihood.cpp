// The measurement model of Eq. (4)–(6): zero potential at the truth, symmetry invariance,
// trimming, covariance options, and the penalty for unexplained points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <numeric>

#include "estimate_test_util.hpp"
#include "ugrasp/estimate/likelihood.hpp"
#include "ugrasp/io/mesh_file.hpp"
#include "ugrasp/shape/box.hpp"
#include "ugrasp/shape/cylinder.hpp"
#include "ugrasp/shape/sphere.hpp"
#include "ugrasp/shape/triangle_mesh.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp {
namespace likelihood_test {
// The same mesh behind a wrapper that does not declare kCostlyQueries: its likelihood queries
// every point, so it is the reference for the bounded evaluation of meshes.
struct PlainMesh {
  const TriangleMesh& mesh;
  SurfacePoint closest(const Vec3& q) const { return mesh.closest(q); }
  SurfacePoint closest_visible(const Vec3& q, const Vec3& v) const {
    return mesh.closest_visible(q, v);
  }
  SurfacePoint sample_surface(Rng& rng) const { return mesh.sample_surface(rng); }
  double area() const { return mesh.area(); }
  double bounding_radius() const { return mesh.bounding_radius(); }
  Eigen::AlignedBox3d bounding_box() const { return mesh.bounding_box(); }
  const Symmetry& symmetry() const { return mesh.symmetry(); }
};

// The mesh again, declared costly, counting its closest-visible queries.
struct CountingMesh : PlainMesh {
  std::size_t* queries;
  SurfacePoint closest_visible(const Vec3& q, const Vec3& v) const {
    ++*queries;
    return mesh.closest_visible(q, v);
  }
};
}  // namespace likelihood_test
template <>
inline constexpr bool kCostlyQueries<likelihood_test::CountingMesh> = true;
}  // namespace ugrasp

namespace ugrasp::estimate {

// Explicit instantiation for every shipped shape (docs/design.md "Style"): the template compiles
// and links for each of them.
template class PointCloudLikelihood<Sphere>;
template class PointCloudLikelihood<Cylinder>;
template class PointCloudLikelihood<Box>;
template class PointCloudLikelihood<TriangleMesh>;

namespace {

using likelihood_test::CountingMesh;
using likelihood_test::PlainMesh;
using testing::kEye;

TEST(KeptPointCount, CeilOfFractionClamped) {
  EXPECT_EQ(kept_point_count(20, 0.8), 16u);  // the 1e-9 guard: 0.8·20 is 16, not 17
  EXPECT_EQ(kept_point_count(9, 0.8), 8u);    // ⌈7.2⌉
  EXPECT_EQ(kept_point_count(13, 0.8), 11u);  // ⌈10.4⌉
  EXPECT_EQ(kept_point_count(18, 0.8), 15u);  // ⌈14.4⌉
  EXPECT_EQ(kept_point_count(10, 1.0), 10u);
  EXPECT_EQ(kept_point_count(1, 0.8), 1u);
  EXPECT_EQ(kept_point_count(5, 1e-6), 1u);
  EXPECT_EQ(kept_point_count(0, 0.8), 0u);
}

// Noise-free visible points of each of the four objects at random poses in front of the eyes:
// the potential at the true pose is zero (each point is its own closest visible model point).
TEST(Likelihood, ZeroPotentialForNoiseFreePointsAtTheTruth) {
  for (const char* name : {"ball", "box", "glue_stick", "horse"}) {
    const AnyShape shape = testing::load_object(name);
    std::visit(
        [&](const auto& s) {
          Rng rng(11);
          for (int trial = 0; trial < 5; ++trial) {
            const Pose truth = testing::random_pose_in_front(rng);
            synth::SynthOptions o;
            o.points = 25;
            o.sigma = 0.0;
            o.seed = 100 + trial;
            const auto cloud = synth::make_synthetic_cloud(s, truth, kEye, o);
            LikelihoodOptions lo;
            lo.keep_fraction = 1.0;
            const PointCloudLikelihood lik(s, cloud.points, kEye, lo);
            EXPECT_LT(lik.potential(truth), 1e-12) << name << " trial " << trial;
            // A 1 cm shift along a random direction is no longer free.
            const Pose shifted(truth.rotation, truth.translation + 0.01 * rng.unit_vector());
            EXPECT_GT(lik.potential(shifted), 1.0) << name << " trial " << trial;
          }
        },
        shape);
  }
}

// Eq. (6) by hand: the sum over the ⌈0.8 m⌉ smallest terms, each |q − x0|²/σ².
TEST(Likelihood, PotentialIsTheSumOfTheKeptSmallestTerms) {
  const Box box(0.055, 0.035, 0.085);
  Rng rng(3);
  const Pose pose = testing::random_pose_in_front(rng);
  std::vector<Vec3> pts;
  for (int i = 0; i < 20; ++i) pts.push_back(pose.translation + rng.in_ball(0.06));
  const PointCloudLikelihood lik(box, pts, kEye);
  ASSERT_EQ(lik.kept_count(), 16u);
  for (int k = 0; k < 10; ++k) {
    const Pose x(rng.rotation(), pose.translation + rng.in_ball(0.02));
    std::vector<double> terms;
    lik.point_potentials(x, terms);
    ASSERT_EQ(terms.size(), 20u);
    const Vec3 view = x.inverse_apply(kEye);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Vec3 q = x.inverse_apply(pts[i]);
      const SurfacePoint s = box.closest_visible(q, view);
      ASSERT_TRUE(s.found);
      EXPECT_NEAR(terms[i], (q - s.point).squaredNorm() / (0.005 * 0.005), 1e-9 * terms[i] + 1e-12);
    }
    std::sort(terms.begin(), terms.end());
    const double expected = std::accumulate(terms.begin(), terms.begin() + 16, 0.0);
    EXPECT_NEAR(lik.potential(x), expected, 1e-9 * expected);
    EXPECT_DOUBLE_EQ(lik.log_likelihood(x), -0.5 * lik.potential(x));
    EXPECT_DOUBLE_EQ(lik.log_likelihood(x, 7.0), -0.5 * lik.potential(x) / 7.0);
  }
}

// A pose and its symmetric twins place the same surface: the same potential.
TEST(Likelihood, SymmetricTwinsHaveTheSamePotential) {
  Rng rng(5);
  auto check = [&](const auto& shape, auto twin_of, const char* what) {
    for (int trial = 0; trial < 20; ++trial) {
      const Pose truth = testing::random_pose_in_front(rng);
      synth::SynthOptions o;
      o.points = 20;
      o.outlier_fraction = 0.1;
      o.seed = 500 + trial;
      const auto cloud = synth::make_synthetic_cloud(shape, truth, kEye, o);
      const PointCloudLikelihood lik(shape, cloud.points, kEye);
      // Any hypothesis near the truth and its twin.
      const Pose x(truth.rotation * exp_so3(rng.in_ball(0.3)),
                   truth.translation + rng.in_ball(0.01));
      const Pose twin = twin_of(x, rng);
      const double a = lik.potential(x), b = lik.potential(twin);
      EXPECT_NEAR(a, b, 1e-9 * std::max(1.0, a)) << what << " trial " << trial;
    }
  };
  const Box box(0.055, 0.035, 0.085);
  for (const Quat& s : box.symmetry().rotations)
    check(
        box, [&](const Pose& x, Rng&) { return Pose(x.rotation * s, x.translation); }, "box");
  const Cylinder cyl(0.014, 0.1);
  check(
      cyl,
      [](const Pose& x, Rng& r) {  // flip, then any twist about the axis
        const Quat flip(Eigen::AngleAxisd(kPi, Vec3::UnitX()));
        const Quat twist(Eigen::AngleAxisd(r.uniform(-kPi, kPi), Vec3::UnitZ()));
        return Pose(x.rotation * flip * twist, x.translation);
      },
      "cylinder");
  const Sphere ball(0.02);
  check(
      ball, [](const Pose& x, Rng& r) { return Pose(r.rotation(), x.translation); }, "sphere");
}

// Trimming: an outlier far from the object is never among the best-explained 80 %.
TEST(Likelihood, TrimmingIgnoresAnInjectedOutlier) {
  const Cylinder cyl(0.014, 0.1);
  Rng rng(8);
  for (int trial = 0; trial < 10; ++trial) {
    const Pose truth = testing::random_pose_in_front(rng);
    synth::SynthOptions o;
    o.points = 9;
    o.sigma = 0.0;
    o.seed = 900 + trial;
    auto pts = synth::make_synthetic_cloud(cyl, truth, kEye, o).points;
    const Vec3 outlier = truth.translation + 0.12 * rng.unit_vector();  // >= 6.6 cm off
    pts.push_back(outlier);  // 10 points: 8 kept with 0.8
    LikelihoodOptions trimmed;
    const PointCloudLikelihood lik(cyl, pts, kEye, trimmed);
    EXPECT_LT(lik.potential(truth), 1e-12);
    LikelihoodOptions all;
    all.keep_fraction = 1.0;
    const PointCloudLikelihood lik_all(cyl, pts, kEye, all);
    const Vec3 q = truth.inverse_apply(outlier);
    const SurfacePoint x0 = cyl.closest_visible(q, truth.inverse_apply(kEye));
    const double expected = (q - x0.point).squaredNorm() / (0.005 * 0.005);
    EXPECT_GT(expected, 100.0);
    EXPECT_NEAR(lik_all.potential(truth), expected, 1e-9 * expected);
  }
}

// Meshes skip the query of points that their bounding box proves trimmed: the potential must be
// bit-identical to querying every point, for every noise model, near and far from the truth,
// with outliers, and for clouds where points are found = false (viewpoint inside the box).
TEST(Likelihood, BoundedMeshEvaluationIsBitIdentical) {
  const TriangleMesh horse = io::read_triangle_mesh(UGRASP_DATA_DIR "/objects/horse.obj");
  const PlainMesh plain{horse};
  static_assert(kCostlyQueries<TriangleMesh> && !kCostlyQueries<PlainMesh>);
  std::size_t queries = 0, terms_total = 0;
  const CountingMesh counting{{horse}, &queries};
  Rng rng(61);
  for (int trial = 0; trial < 12; ++trial) {
    const Pose truth = testing::random_pose_in_front(rng);
    synth::SynthOptions o;
    o.points = 13 + trial % 3 * 7;  // 13, 20, 27
    o.outlier_fraction = 0.15;
    o.seed = 610 + trial;
    const auto pts = synth::make_synthetic_cloud(horse, truth, kEye, o).points;
    for (int mode = 0; mode < 3; ++mode) {
      LikelihoodOptions lo;
      if (mode == 1) lo.noise.ray_stretch = 1.7;
      if (mode == 2) lo.noise.covariance = Mat3(Vec3(2e-5, 4e-5, 1e-4).asDiagonal());
      const PointCloudLikelihood fast(horse, pts, kEye, lo);
      const PointCloudLikelihood slow(plain, pts, kEye, lo);
      const PointCloudLikelihood counted(counting, pts, kEye, lo);
      for (int k = 0; k < 200; ++k) {
        const double spread = k < 100 ? 0.01 : 0.1;
        const Pose x(rng.rotation(), truth.translation + rng.in_ball(spread));
        const double a = fast.potential(x), b = slow.potential(x);
        ASSERT_EQ(a, b) << "trial " << trial << " mode " << mode << " pose " << k;
        ASSERT_EQ(counted.potential(x), b);
        terms_total += pts.size();
      }
    }
  }
  // Some points were proven trimmed without a query (poses up to 10 cm off, 15 % outliers).
  EXPECT_LT(queries, terms_total);
  std::printf("bounded mesh likelihood: %zu of %zu points queried\n", queries, terms_total);
}

// Ray stretch: C_i = σ²(I + (k² − 1) u uᵀ); full covariance: rᵀC⁻¹r with r in the world frame.
TEST(Likelihood, CovarianceOptions) {
  const Sphere ball(0.02);
  const Pose pose(Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized())), Vec3(-0.3, 0.05, 0.0));
  // One point straight along the ray through the sphere centre, 3 mm beyond the near surface
  // point toward the eye: its residual is along the viewing ray.
  const Vec3 u = (pose.translation - kEye).normalized();
  const Vec3 near_point = pose.translation - 0.02 * u;
  const Vec3 d = near_point - 0.003 * u;
  LikelihoodOptions lo;
  lo.keep_fraction = 1.0;
  lo.noise.ray_stretch = 2.0;
  const PointCloudLikelihood ray(ball, {d}, kEye, lo);
  EXPECT_NEAR(ray.potential(pose), (0.003 * 0.003) / (0.005 * 0.005) / 4.0, 1e-9);
  // A residual perpendicular to its own ray is not stretched: a point beside the sphere seen
  // from a viewpoint whose ray to it is perpendicular to the residual.
  const Vec3 side = pose.translation + Vec3(0, 0, 0.023);  // 3 mm above the top
  const Vec3 eye_side = side + Vec3(0.2, 0, 0);            // looks along -x at it
  const PointCloudLikelihood ray_side(ball, {side}, eye_side, lo);
  const double top_res2 = [&] {
    const Vec3 q = pose.inverse_apply(side);
    const SurfacePoint s = ball.closest_visible(q, pose.inverse_apply(eye_side));
    return (q - s.point).squaredNorm();
  }();
  EXPECT_NEAR(ray_side.potential(pose), top_res2 / (0.005 * 0.005), 1e-6);

  Mat3 c;
  c << 4e-5, 1e-5, 0, 1e-5, 2e-5, -5e-6, 0, -5e-6, 3e-5;
  LikelihoodOptions full;
  full.keep_fraction = 1.0;
  full.noise.covariance = c;
  const PointCloudLikelihood lik_full(ball, {d}, kEye, full);
  const Vec3 r = d - near_point;  // world-frame residual
  EXPECT_NEAR(lik_full.potential(pose), r.dot(c.inverse() * r), 1e-9);
}

TEST(Likelihood, UnexplainedPointGetsTheFinitePenalty) {
  const Sphere ball(0.05);
  LikelihoodOptions lo;
  lo.keep_fraction = 1.0;
  // The viewpoint is inside the sphere under the identity pose: nothing faces it.
  const PointCloudLikelihood lik(ball, {Vec3(0.06, 0, 0), Vec3(0, 0.07, 0)}, Vec3(0.01, 0, 0), lo);
  EXPECT_DOUBLE_EQ(lik.unexplained_potential(), 1.0 / (0.005 * 0.005));
  EXPECT_DOUBLE_EQ(lik.potential(Pose::identity()), 2.0 / (0.005 * 0.005));
  // Moved away, the viewpoint is outside and both points are explained.
  EXPECT_LT(lik.potential(Pose(Quat::Identity(), Vec3(-0.2, 0, 0))), 2.0 / (0.005 * 0.005));
}

TEST(Likelihood, RejectsInvalidInput) {
  const Sphere ball(0.02);
  const std::vector<Vec3> pts{Vec3(0.1, 0, 0)};
  EXPECT_THROW(PointCloudLikelihood(ball, {}, kEye), std::invalid_argument);
  EXPECT_THROW(PointCloudLikelihood(ball, {Vec3(std::nan(""), 0, 0)}, kEye), std::invalid_argument);
  EXPECT_THROW(PointCloudLikelihood(ball, pts, Vec3(INFINITY, 0, 0)), std::invalid_argument);
  LikelihoodOptions o;
  o.keep_fraction = 0.0;
  EXPECT_THROW(PointCloudLikelihood(ball, pts, kEye, o), std::invalid_argument);
  o.keep_fraction = 1.5;
  EXPECT_THROW(PointCloudLikelihood(ball, pts, kEye, o), std::invalid_argument);
  o = {};
  o.noise.sigma = 0.0;
  EXPECT_THROW(PointCloudLikelihood(ball, pts, kEye, o), std::invalid_argument);
  o = {};
  o.noise.ray_stretch = 0.5;
  EXPECT_THROW(PointCloudLikelihood(ball, pts, kEye, o), std::invalid_argument);
  o = {};
  o.noise.covariance = Mat3::Identity() * -1e-4;
  EXPECT_THROW(PointCloudLikelihood(ball, pts, kEye, o), std::invalid_argument);
}

}  // namespace
}  // namespace ugrasp::estimate
