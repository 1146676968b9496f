// Synthetic clouds: exact counts, points on the visible surface within the noise, the noise
// covariance, outliers, both density biases against their closed-form/quadrature predictions,
// exact mesh occlusion, determinism, bad options, and the truth record.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <vector>

#include "io/io_test_util.hpp"
#include "ugrasp/io/mesh_file.hpp"
#include "ugrasp/io/output_file.hpp"
#include "ugrasp/shape/box.hpp"
#include "ugrasp/shape/cylinder.hpp"
#include "ugrasp/shape/sphere.hpp"
#include "ugrasp/shape/triangle_mesh.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp {
namespace {

using synth::make_synthetic_cloud;
using synth::SynthOptions;
using test::input_error_of;
using ::testing::HasSubstr;

// An object on an iCub-like table (x < 0 ahead of the robot), rotated, and a viewpoint 0.41 m
// away from which three faces of the box are visible (object-frame direction (0.3, 0.12, 0.25)).
const Pose kPose(Quat(Eigen::AngleAxisd(0.3, Vec3(0.2, -0.4, 1).normalized())),
                 Vec3(-0.35, 0.02, -0.1));
const Vec3 kViewpoint = kPose * Vec3(0.3, 0.12, 0.25);

// The box face (0..5 = +x,-x,+y,-y,+z,-z) that a surface point (object frame) lies on.
int box_face(const Box& box, const Vec3& p_obj) {
  const Vec3 n = box.closest(p_obj).normal;
  int axis = 0;
  n.cwiseAbs().maxCoeff(&axis);
  return 2 * axis + (n[axis] > 0 ? 0 : 1);
}

Vec3 face_normal(int f) {
  Vec3 n = Vec3::Zero();
  n[f / 2] = f % 2 == 0 ? 1.0 : -1.0;
  return n;
}

template <class S>
void expect_on_visible_surface(const S& shape, const synth::SyntheticCloud& c, double tol) {
  const Vec3 v_obj = c.pose.inverse_apply(c.viewpoint);
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    if (c.is_outlier[i]) continue;
    const Vec3 x = c.pose.inverse_apply(c.surface_points[i]);
    const SurfacePoint s = shape.closest(x);
    ASSERT_LT((s.point - x).norm(), 1e-12) << "point " << i << " is not on the surface";
    const Vec3 n = c.pose.rotation.conjugate() * c.surface_normals[i];
    ASSERT_GT(n.dot(v_obj - x), 0.0) << "point " << i << " faces away from the viewpoint";
    ASSERT_LT((c.points[i] - c.surface_points[i]).norm(), tol) << "point " << i;
  }
}

TEST(SyntheticCloud, CountsAreExact) {
  const Box box(0.055, 0.035, 0.085);
  for (double f : {0.0, 0.1, 0.25, 1.0}) {
    SynthOptions o;
    o.points = 20;
    o.outlier_fraction = f;
    const auto c = make_synthetic_cloud(box, kPose, kViewpoint, o);
    ASSERT_EQ(c.points.size(), 20u);
    ASSERT_EQ(c.outlier_indices.size(), static_cast<std::size_t>(std::llround(20 * f)));
    std::size_t flagged = 0;
    for (bool b : c.is_outlier) flagged += b;
    EXPECT_EQ(flagged, c.outlier_indices.size());
    for (std::size_t k : c.outlier_indices) EXPECT_TRUE(c.is_outlier[k]);
    EXPECT_TRUE(std::is_sorted(c.outlier_indices.begin(), c.outlier_indices.end()));
  }
}

TEST(SyntheticCloud, NoiseFreePointsLieOnTheVisibleSurfaceOfEveryShape) {
  SynthOptions o;
  o.points = 2000;
  o.sigma = 0.0;
  expect_on_visible_surface(Box(0.055, 0.035, 0.085),
                            make_synthetic_cloud(Box(0.055, 0.035, 0.085), kPose, kViewpoint, o),
                            1e-15);
  expect_on_visible_surface(Cylinder(0.014, 0.1),
                            make_synthetic_cloud(Cylinder(0.014, 0.1), kPose, kViewpoint, o),
                            1e-15);
  expect_on_visible_surface(Sphere(0.02), make_synthetic_cloud(Sphere(0.02), kPose, kViewpoint, o),
                            1e-15);
  const TriangleMesh horse = io::read_triangle_mesh(UGRASP_DATA_DIR "/objects/horse.obj");
  expect_on_visible_surface(horse, make_synthetic_cloud(horse, kPose, kViewpoint, o), 1e-15);
}

TEST(SyntheticCloud, NoisyPointsStayWithinTheNoiseOfTheSurface) {
  SynthOptions o;
  o.points = 5000;
  o.sigma = 0.005;
  const Cylinder cyl(0.014, 0.1);
  const auto c = make_synthetic_cloud(cyl, kPose, kViewpoint, o);
  // |e| > 6 sigma has probability 1e-7 for a 3-D Gaussian.
  expect_on_visible_surface(cyl, c, 6 * o.sigma);
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const double d =
        (cyl.closest(kPose.inverse_apply(c.points[i])).point - kPose.inverse_apply(c.points[i]))
            .norm();
    ASSERT_LT(d, 6 * o.sigma);
  }
}

TEST(SyntheticCloud, NoiseCovarianceIsSigmaSquaredAndStretchesAlongTheRay) {
  const Sphere ball(0.02);
  for (double stretch : {1.0, 2.0}) {
    SynthOptions o;
    o.points = 40000;
    o.sigma = 0.005;
    o.depth_stretch = stretch;
    const auto c = make_synthetic_cloud(ball, kPose, kViewpoint, o);
    double along = 0, across = 0;
    Vec3 mean = Vec3::Zero();
    Mat3 cov = Mat3::Zero();
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      const Vec3 e = c.points[i] - c.surface_points[i];
      const Vec3 ray = (c.surface_points[i] - kViewpoint).normalized();
      along += std::pow(e.dot(ray), 2);
      across += e.squaredNorm() - std::pow(e.dot(ray), 2);
      mean += e;
      cov += e * e.transpose();
    }
    const double n = static_cast<double>(c.points.size());
    const double s2 = o.sigma * o.sigma;
    // Relative standard error of a variance estimate: sqrt(2/n) = 0.7 %; allow 4 %.
    EXPECT_NEAR(along / n / s2, stretch * stretch, 0.04 * stretch * stretch);
    EXPECT_NEAR(across / (2 * n) / s2, 1.0, 0.04);
    EXPECT_LT((mean / n).norm(), 5 * o.sigma * stretch / std::sqrt(n));
    if (stretch == 1.0) {
      const Mat3 c_hat = cov / n / s2;
      EXPECT_LT((c_hat - Mat3::Identity()).cwiseAbs().maxCoeff(), 0.04);
    }
  }
}

TEST(SyntheticCloud, OutliersAreUniformInTheGrownBoundingBox) {
  const Box box(0.055, 0.035, 0.085);
  SynthOptions o;
  o.points = 4000;
  o.outlier_fraction = 0.5;
  o.outlier_margin = 0.03;
  const auto c = make_synthetic_cloud(box, kPose, kViewpoint, o);
  ASSERT_EQ(c.outlier_indices.size(), 2000u);
  Eigen::AlignedBox3d world;
  for (int k = 0; k < 8; ++k)
    world.extend(kPose *
                 box.bounding_box().corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
  const Vec3 lo = world.min() - Vec3::Constant(0.03), hi = world.max() + Vec3::Constant(0.03);
  Vec3 mean = Vec3::Zero();
  for (std::size_t k : c.outlier_indices) {
    const Vec3& p = c.points[k];
    ASSERT_TRUE((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) << k;
    EXPECT_EQ(c.surface_normals[k], Vec3::Zero());
    mean += p;
  }
  mean /= 2000.0;
  // Uniform: the mean is the box centre, within 4 standard errors (side / sqrt(12 n)).
  const Vec3 centre = 0.5 * (lo + hi);
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(mean[a], centre[a], 4 * (hi[a] - lo[a]) / std::sqrt(12.0 * 2000.0)) << a;
}

// Fraction of points on each box face, from n noise-free points.
std::array<double, 6> face_fractions(const Box& box, const synth::SyntheticCloud& c) {
  std::array<double, 6> f{};
  for (std::size_t i = 0; i < c.points.size(); ++i)
    f[static_cast<std::size_t>(box_face(box, c.pose.inverse_apply(c.surface_points[i])))] += 1.0;
  for (double& x : f) x /= static_cast<double>(c.points.size());
  return f;
}

// Integral of exp(kd n.b + kv n.u(x)) over the visible part of each face, by the midpoint rule.
std::array<double, 6> predicted_fractions(const Box& box, const Pose& pose, const Vec3& viewpoint,
                                          const Vec3& b, double kd, double kv) {
  const Vec3 v = pose.inverse_apply(viewpoint);
  const Vec3 h = 0.5 * box.sides();
  std::array<double, 6> w{};
  const int grid = 300;
  for (int f = 0; f < 6; ++f) {
    const int a = f / 2, u = (a + 1) % 3, t = (a + 2) % 3;
    const Vec3 n = face_normal(f);
    double sum = 0;
    for (int i = 0; i < grid; ++i)
      for (int j = 0; j < grid; ++j) {
        Vec3 x = Vec3::Zero();
        x[a] = n[a] * h[a];
        x[u] = -h[u] + (i + 0.5) * 2 * h[u] / grid;
        x[t] = -h[t] + (j + 0.5) * 2 * h[t] / grid;
        if (n.dot(v - x) <= 0) continue;
        sum += std::exp(kd * n.dot(b) + kv * n.dot((v - x).normalized()));
      }
    w[static_cast<std::size_t>(f)] = sum * (4 * h[u] * h[t]) / (grid * grid);
  }
  double total = 0;
  for (double x : w) total += x;
  for (double& x : w) x /= total;
  return w;
}

void expect_fractions(const std::array<double, 6>& got, const std::array<double, 6>& want,
                      double n) {
  for (int f = 0; f < 6; ++f) {
    const double p = want[static_cast<std::size_t>(f)];
    const double se = std::sqrt(std::max(p * (1 - p), 1e-12) / n);
    EXPECT_NEAR(got[static_cast<std::size_t>(f)], p, 4 * se + 1e-3) << "face " << f;
  }
}

TEST(SyntheticCloud, UnbiasedPointsAreUniformOverTheVisibleArea) {
  const Box box(0.055, 0.035, 0.085);
  SynthOptions o;
  o.points = 20000;
  o.sigma = 0;
  const auto c = make_synthetic_cloud(box, kPose, kViewpoint, o);
  const auto want = predicted_fractions(box, kPose, kViewpoint, Vec3::UnitX(), 0, 0);
  // Three faces are visible from this viewpoint.
  EXPECT_EQ(std::count_if(want.begin(), want.end(), [](double p) { return p > 0; }), 3);
  expect_fractions(face_fractions(box, c), want, 20000);
}

TEST(SyntheticCloud, DirectionBiasPutsMostPointsOnTheFavouredFace) {
  // The paper's box: most points on the front face (Sec. 5.3.1, Fig. 13).
  const Box box(0.055, 0.035, 0.085);
  const Vec3 v_obj = kPose.inverse_apply(kViewpoint);
  int front = 0;  // the visible face most squarely facing the camera
  double best = -1;
  for (int f = 0; f < 6; ++f) {
    const Vec3 n = face_normal(f);
    const double c = n.dot(v_obj.normalized());
    if (c > best) best = c, front = f;
  }
  SynthOptions o;
  o.points = 20000;
  o.sigma = 0;
  o.bias.direction = face_normal(front);
  o.bias.direction_strength = 3.0;
  const auto c = make_synthetic_cloud(box, kPose, kViewpoint, o);
  const auto got = face_fractions(box, c);
  const auto want = predicted_fractions(box, kPose, kViewpoint, o.bias.direction, 3.0, 0.0);
  expect_fractions(got, want, 20000);
  EXPECT_GT(got[static_cast<std::size_t>(front)], 0.75);  // "most points on the front face"
  // A direction between two face normals is allowed too (density exp(kd n.b) is general).
  o.bias.direction = Vec3(1, 1, 0.3);
  const auto c2 = make_synthetic_cloud(box, kPose, kViewpoint, o);
  expect_fractions(
      face_fractions(box, c2),
      predicted_fractions(box, kPose, kViewpoint, o.bias.direction.normalized(), 3.0, 0.0), 20000);
}

TEST(SyntheticCloud, ViewBiasFavoursFacesSeenHeadOn) {
  const Box box(0.055, 0.035, 0.085);
  SynthOptions o;
  o.points = 20000;
  o.sigma = 0;
  o.bias.view_strength = 4.0;
  const auto c = make_synthetic_cloud(box, kPose, kViewpoint, o);
  expect_fractions(face_fractions(box, c),
                   predicted_fractions(box, kPose, kViewpoint, Vec3::UnitX(), 0.0, 4.0), 20000);
}

// Two boxes as one triangle mesh: a plate and a cube floating above its centre.
TriangleMesh plate_and_cube() {
  std::vector<Vec3> v;
  std::vector<TriangleMesh::Triangle> t;
  auto add_box = [&](const Vec3& lo, const Vec3& hi) {
    const auto base = static_cast<std::int32_t>(v.size());
    for (int k = 0; k < 8; ++k)
      v.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
    const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads) {
      t.push_back({base + q[0], base + q[1], base + q[2]});
      t.push_back({base + q[0], base + q[2], base + q[3]});
    }
  };
  add_box(Vec3(-0.05, -0.05, -0.01), Vec3(0.05, 0.05, 0.0));
  add_box(Vec3(-0.01, -0.01, 0.02), Vec3(0.01, 0.01, 0.04));
  return TriangleMesh(v, t, "plate_and_cube");
}

TEST(SyntheticCloud, MeshOcclusionIsExact) {
  const TriangleMesh mesh = plate_and_cube();
  ASSERT_TRUE(mesh.report().closed());
  const Vec3 viewpoint(0, 0, 0.5);  // straight above
  // The cube's shadow on the plate top (z = 0), seen from the viewpoint: the cube's top face
  // (half side 0.01 at z = 0.04) projects to half side 0.01 * 0.5 / 0.46.
  const double shadow = 0.01 * 0.5 / 0.46;
  SynthOptions o;
  o.points = 20000;
  o.sigma = 0;
  auto count_in_shadow = [&](const synth::SyntheticCloud& c, double half) {
    int n = 0;
    for (const Vec3& p : c.surface_points)
      if (std::abs(p.z()) < 1e-12 && std::abs(p.x()) < half && std::abs(p.y()) < half) ++n;
    return n;
  };
  const auto with = make_synthetic_cloud(mesh, Pose(), viewpoint, o);
  EXPECT_EQ(count_in_shadow(with, shadow - 1e-9), 0);
  EXPECT_GT(with.occluded, 0u);
  // Just outside the shadow the plate is visible: the ring between shadow and shadow + 3 mm
  // holds its share of the points.
  const int ring = count_in_shadow(with, shadow + 0.003) - count_in_shadow(with, shadow);
  EXPECT_GT(ring, 50);
  o.occlusion = false;
  const auto without = make_synthetic_cloud(mesh, Pose(), viewpoint, o);
  EXPECT_GT(count_in_shadow(without, shadow - 1e-9), 100);
  EXPECT_EQ(without.occluded, 0u);
}

TEST(SyntheticCloud, DeterministicWithSeed) {
  const TriangleMesh horse = io::read_triangle_mesh(UGRASP_DATA_DIR "/objects/horse.obj");
  SynthOptions o;
  o.points = 25;
  o.outlier_fraction = 0.2;
  o.bias.direction_strength = 2;
  o.seed = 42;
  const auto a = make_synthetic_cloud(horse, kPose, kViewpoint, o);
  const auto b = make_synthetic_cloud(horse, kPose, kViewpoint, o);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.outlier_indices, b.outlier_indices);
  o.seed = 43;
  const auto c = make_synthetic_cloud(horse, kPose, kViewpoint, o);
  EXPECT_NE(a.points, c.points);
  // The surface measurements do not move when the outlier count changes.
  o.seed = 42;
  o.outlier_fraction = 0.0;
  const auto d = make_synthetic_cloud(horse, kPose, kViewpoint, o);
  std::vector<Vec3> inliers_a;
  for (std::size_t i = 0; i < a.points.size(); ++i)
    if (!a.is_outlier[i]) inliers_a.push_back(a.points[i]);
  ASSERT_EQ(inliers_a.size(), 20u);
  for (std::size_t j = 0; j < inliers_a.size(); ++j) EXPECT_EQ(inliers_a[j], d.points[j]) << j;
}

TEST(SyntheticCloud, BadOptionsNameTheField) {
  const Sphere ball(0.02);
  auto err = [&](auto change) {
    SynthOptions o;
    change(o);
    return input_error_of([&] { make_synthetic_cloud(ball, kPose, kViewpoint, o); });
  };
  EXPECT_THAT(err([](SynthOptions& o) { o.points = 0; }), HasSubstr("synth: points must be"));
  EXPECT_THAT(err([](SynthOptions& o) { o.sigma = -1; }), HasSubstr("sigma must be >= 0"));
  EXPECT_THAT(err([](SynthOptions& o) { o.sigma = std::nan(""); }), HasSubstr("sigma"));
  EXPECT_THAT(err([](SynthOptions& o) { o.depth_stretch = 0; }), HasSubstr("depth_stretch"));
  EXPECT_THAT(err([](SynthOptions& o) { o.outlier_fraction = 1.5; }),
              HasSubstr("outlier_fraction must be in [0, 1]"));
  EXPECT_THAT(err([](SynthOptions& o) { o.outlier_margin = -0.1; }), HasSubstr("outlier_margin"));
  // Far above any scene, and large enough to overflow the outlier box and float output.
  EXPECT_THAT(err([](SynthOptions& o) { o.outlier_margin = 1e308; }),
              HasSubstr("outlier_margin must be in [0, 100] m"));
  EXPECT_THAT(err([](SynthOptions& o) {
                o.bias.direction_strength = 1;
                o.bias.direction = Vec3::Zero();
              }),
              HasSubstr("bias.direction must be a finite, non-zero vector"));
  EXPECT_THAT(err([](SynthOptions& o) { o.bias.view_strength = -2; }),
              HasSubstr("bias.view_strength"));
  EXPECT_THAT(input_error_of([&] {
                make_synthetic_cloud(ball, kPose, Vec3(0, std::nan(""), 0), SynthOptions{});
              }),
              HasSubstr("viewpoint must be finite"));
}

TEST(SyntheticCloud, ViewpointInsideTheObjectIsAnErrorNotAHang) {
  const Box box(0.055, 0.035, 0.085);
  SynthOptions o;
  o.max_draws = 200000;
  EXPECT_THAT(input_error_of([&] { make_synthetic_cloud(box, kPose, kPose.translation, o); }),
              HasSubstr("no surface point faces the viewpoint"));
  // A bias toward a face the camera cannot see, too strong to be met within the budget.
  const Vec3 v_obj = kPose.inverse_apply(kViewpoint);
  o.bias.direction = -v_obj;
  o.bias.direction_strength = 20;
  EXPECT_THAT(input_error_of([&] { make_synthetic_cloud(box, kPose, kViewpoint, o); }),
              HasSubstr("rejected almost every one of 200000 surface draws"));
}

// Found in review: with the old budget of 10^5 draws per point, a million points biased toward a
// hidden face ran for hours before failing. The rate projection stops it at the first check
// after 10^6 draws (2^20 = 1048576), having made no point.
TEST(SyntheticCloud, HopelessLargeRequestFailsAfterAMillionDraws) {
  const Box box(0.055, 0.035, 0.085);
  SynthOptions o;
  o.points = 1000000;
  o.bias.direction = -kPose.inverse_apply(kViewpoint);
  o.bias.direction_strength = 20;
  EXPECT_THAT(input_error_of([&] { make_synthetic_cloud(box, kPose, kViewpoint, o); }),
              HasSubstr("rejected almost every one of 1048576 surface draws (0 of 1000000 "
                        "surface points made, draw budget 1001000000)"));
}

// ... while a large request that the rate can meet is not stopped by the projection.
TEST(SyntheticCloud, LargeBiasedRequestStillCompletes) {
  const Box box(0.055, 0.035, 0.085);
  SynthOptions o;
  o.points = 300000;
  o.sigma = 0;
  o.bias.direction = Vec3::UnitX();  // the +x face is visible from kViewpoint
  o.bias.direction_strength = 5;
  const auto c = make_synthetic_cloud(box, kPose, kViewpoint, o);
  ASSERT_EQ(c.points.size(), 300000u);
  EXPECT_GT(c.surface_draws, 1048576u);  // past the first projection checks
  EXPECT_LT(c.surface_draws, 10u * 300000u);
}

TEST(SyntheticCloud, TruthRecordRoundTrips) {
  test::ScratchDir dir("synth");
  const Box box(0.055, 0.035, 0.085);
  SynthOptions o;
  o.points = 12;
  o.outlier_fraction = 0.25;
  o.sigma = 0.004;
  o.depth_stretch = 1.5;
  o.bias.direction = Vec3(0, 1, 0);
  o.bias.direction_strength = 2.5;
  o.bias.view_strength = 0.5;
  o.seed = 9;
  const auto c = make_synthetic_cloud(box, kPose, kViewpoint, o);
  const std::string path = dir.file("t.truth.json");
  io::write_file_atomically(path, synth::truth_to_json(c, "box:0.055,0.035,0.085", "t.ply"));
  const synth::SyntheticTruth t = synth::read_truth_file(path);
  EXPECT_EQ(t.shape_spec, "box:0.055,0.035,0.085");
  EXPECT_EQ(t.cloud_file, "t.ply");
  EXPECT_LT((t.pose.translation - kPose.translation).norm(), 1e-15);
  EXPECT_LT(rotation_angle(t.pose.rotation, kPose.rotation), 1e-9);
  EXPECT_EQ(t.viewpoint, kViewpoint);
  EXPECT_EQ(t.options.points, 12u);
  EXPECT_EQ(t.options.sigma, 0.004);
  EXPECT_EQ(t.options.depth_stretch, 1.5);
  EXPECT_EQ(t.options.bias.direction, Vec3(0, 1, 0));
  EXPECT_EQ(t.options.bias.direction_strength, 2.5);
  EXPECT_EQ(t.options.seed, 9u);
  EXPECT_EQ(t.outlier_indices, c.outlier_indices);
  ASSERT_EQ(t.surface_points.size(), 12u);
  for (std::size_t i = 0; i < 12; ++i) {
    if (c.is_outlier[i])
      EXPECT_TRUE(std::isnan(t.surface_points[i].x()));
    else
      EXPECT_EQ(t.surface_points[i], c.surface_points[i]);
  }
  io::write_file_atomically(path, "{\"format\": \"ugrasp.truth/1\"}");
  EXPECT_THAT(input_error_of([&] { synth::read_truth_file(path); }),
              HasSubstr("missing field 'shape'"));
}

}  // namespace
}  // namespace ugrasp

// Every shipped shape instantiates the generator (Sophus-style explicit instantiation).
namespace ugrasp::synth {
template SyntheticCloud make_synthetic_cloud<Sphere>(const Sphere&, const Pose&, const Vec3&,
                                                     const SynthOptions&);
template SyntheticCloud make_synthetic_cloud<Cylinder>(const Cylinder&, const Pose&, const Vec3&,
                                                       const SynthOptions&);
template SyntheticCloud make_synthetic_cloud<Box>(const Box&, const Pose&, const Vec3&,
                                                  const SynthOptions&);
template SyntheticCloud make_synthetic_cloud<TriangleMesh>(const TriangleMesh&, const Pose&,
                                                           const Vec3&, const SynthOptions&);
static_assert(detail::TriangleSoup<TriangleMesh> && !detail::TriangleSoup<Box>);
}  // namespace ugrasp::synth
