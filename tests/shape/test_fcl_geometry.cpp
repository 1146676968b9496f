// FCL geometry against our own exact closest-point queries: distances for every shape and
// model, nearest points through the mesh-mesh route (docs/design.md "Dependencies": FCL's
// mesh-primitive nearest points are unreliable), and the convex hull.
#include <gtest/gtest.h>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/distance.h>

#include "shape/mesh_fixtures.hpp"
#include "ugrasp/io/mesh_file.hpp"
#include "ugrasp/shape/fcl_geometry.hpp"

using namespace ugrasp;

namespace {

fcl::Transform3d to_fcl(const Pose& p) { return p.isometry(); }

double fcl_distance(const FclGeometry& a, const Pose& pa, const FclGeometry& b, const Pose& pb,
                    fcl::DistanceResultd* result = nullptr) {
  fcl::DistanceRequestd request(true);
  request.gjk_solver_type = fcl::GST_INDEP;
  request.distance_tolerance = 1e-10;
  fcl::DistanceResultd local;
  fcl::DistanceResultd& out = result ? *result : local;
  return fcl::distance(a.get(), to_fcl(pa), b.get(), to_fcl(pb), request, out);
}

// Distance from a small ball at world point p to the shape at `pose`, through FCL, against our
// closest point (p outside the shape, farther than the ball radius).
template <class S>
void check_point_distances(const S& shape, const FclGeometry& geometry, double tol,
                           std::uint64_t seed) {
  Rng rng(seed);
  const double r = 1e-4;
  const FclGeometry ball = fcl_geometry(Sphere(r));
  int checked = 0;
  for (int k = 0; k < 300; ++k) {
    const Pose pose(rng.rotation(), rng.in_ball(0.2));
    const Vec3 local = shape.bounding_box().center() +
                       rng.unit_vector() * shape.bounding_radius() * rng.uniform(0.9, 2.0);
    const SurfacePoint c = shape.closest(local);
    const double ours = (c.point - local).norm();
    // Outside: the outward normal points toward q (for meshes: q on the front of its triangle).
    if (ours < 2 * r || c.normal.dot(local - c.point) <= 0) continue;
    ++checked;
    EXPECT_NEAR(fcl_distance(geometry, pose, ball, Pose(Quat::Identity(), pose * local)), ours - r,
                tol)
        << "k=" << k;
  }
  EXPECT_GT(checked, 100);
}

}  // namespace

TEST(FclGeometry, PrimitiveTypesAndDistances) {
  const Sphere s(0.02);
  const Cylinder c(0.014, 0.1);
  const Box b(0.055, 0.035, 0.085);
  EXPECT_EQ(fcl_geometry(AnyShape(s))->getNodeType(), fcl::GEOM_SPHERE);
  EXPECT_EQ(fcl_geometry(AnyShape(c))->getNodeType(), fcl::GEOM_CYLINDER);
  EXPECT_EQ(fcl_geometry(AnyShape(b))->getNodeType(), fcl::GEOM_BOX);
  check_point_distances(s, fcl_geometry(s), 1e-6, 1);
  check_point_distances(c, fcl_geometry(c), 1e-6, 2);
  check_point_distances(b, fcl_geometry(b), 1e-6, 3);
}

TEST(FclGeometry, MeshDistancesMatchOurClosestPoint) {
  // The distance value FCL computes between a mesh and a primitive is right (docs/design.md
  // "Dependencies").
  const TriangleMesh horse = io::read_triangle_mesh(UGRASP_DATA_DIR "/objects/horse.obj");
  const FclGeometry g = fcl_geometry(AnyShape(horse));
  EXPECT_EQ(g->getNodeType(), fcl::BV_OBBRSS);
  check_point_distances(horse, g, 1e-7, 4);
  const TriangleMesh duck = io::read_triangle_mesh(test::kAssimpModels + "/Collada/duck.dae", 0.05);
  check_point_distances(duck, fcl_geometry(duck), 1e-7, 5);
}

TEST(FclGeometry, MeshMeshNearestPointsMatchOurClosestPoint) {
  // A point as a tiny triangle mesh: the mesh-mesh nearest point on the horse is our closest
  // point (to the probe's size), in the world frame, under arbitrary poses.
  const TriangleMesh horse = io::read_triangle_mesh(UGRASP_DATA_DIR "/objects/horse.obj");
  const FclGeometry g = fcl_triangle_model(AnyShape(horse));
  const double e = 1e-7;
  const TriangleMesh probe({{0, 0, 0}, {e, 0, 0}, {0, e, 0}}, {{0, 1, 2}});
  const FclGeometry pg = fcl_triangle_model(AnyShape(probe));
  Rng rng(6);
  for (int k = 0; k < 300; ++k) {
    const Pose pose(rng.rotation(), rng.in_ball(0.3));
    const Vec3 local = rng.unit_vector() * rng.uniform(0.04, 0.1);
    fcl::DistanceResultd res;
    const double d = fcl_distance(g, pose, pg, Pose(Quat::Identity(), pose * local), &res);
    const SurfacePoint c = horse.closest(local);
    EXPECT_NEAR(d, (c.point - local).norm(), 2 * e);
    EXPECT_LT((pose.inverse_apply(res.nearest_points[0]) - c.point).norm(), 1e-6) << "k=" << k;
  }
}

TEST(FclGeometry, TessellatedPrimitivesAreCloseToTheTrueSurface) {
  // Faces of the tessellation lie inside the surface by at most r (1 - cos(pi / segments)).
  const Cylinder c(0.014, 0.1);
  const Sphere s(0.02);
  const FclGeometry tc = fcl_triangle_model(AnyShape(c), 64),
                    ts = fcl_triangle_model(AnyShape(s), 64);
  EXPECT_EQ(tc->getNodeType(), fcl::BV_OBBRSS);
  const FclGeometry ball = fcl_geometry(Sphere(1e-4));
  Rng rng(7);
  for (int k = 0; k < 200; ++k) {
    const Vec3 p = rng.unit_vector() * 0.08;
    const double sag_c = 0.014 * (1 - std::cos(kPi / 64)), sag_s = 0.02 * (1 - std::cos(kPi / 32));
    const double dc = fcl_distance(tc, Pose(), ball, Pose(Quat::Identity(), p)) + 1e-4;
    const double ds = fcl_distance(ts, Pose(), ball, Pose(Quat::Identity(), p)) + 1e-4;
    const double true_c = (c.closest(p).point - p).norm(), true_s = (s.closest(p).point - p).norm();
    EXPECT_GE(dc, true_c - 1e-7);
    EXPECT_LE(dc, true_c + sag_c + 1e-7);
    EXPECT_GE(ds, true_s - 1e-7);
    EXPECT_LE(ds, true_s + sag_s + 1e-7);
  }
}

TEST(FclGeometry, ConvexHullIsClosedContainsTheMeshAndMatchesFcl) {
  const TriangleMesh horse = io::read_triangle_mesh(UGRASP_DATA_DIR "/objects/horse.obj");
  const TriangleMesh hull = horse.convex_hull();
  EXPECT_TRUE(hull.report().closed()) << hull.report().summary();
  EXPECT_GT(hull.volume(), horse.volume());
  EXPECT_LT(hull.vertices().size(), horse.vertices().size());
  for (const Vec3& p : horse.vertices())  // every vertex inside or on every hull face plane
    for (std::size_t i = 0; i < hull.num_triangles(); ++i)
      EXPECT_LE(hull.face_normals()[i].dot(p - hull.vertices()[hull.triangles()[i][0]]), 1e-12);
  // The unit cube's hull is itself.
  const TriangleMesh cube = io::read_triangle_mesh(test::kAssimpModels + "/OBJ/box.obj");
  const TriangleMesh cube_hull = cube.convex_hull();
  EXPECT_EQ(cube_hull.vertices().size(), 8u);
  EXPECT_NEAR(cube_hull.volume(), 1.0, 1e-12);
  EXPECT_NEAR(cube_hull.area(), 6.0, 1e-12);
  // FCL's GJK on the Convex against our exact queries on the hull mesh.
  const FclGeometry g = fcl_geometry(AnyShape(horse), MeshCollisionModel::kConvexHull);
  EXPECT_EQ(g->getNodeType(), fcl::GEOM_CONVEX);
  check_point_distances(hull, g, 1e-6, 8);
  // A flat mesh has no solid hull.
  const TriangleMesh sheet({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}});
  EXPECT_THROW(sheet.convex_hull(), std::invalid_argument);
  EXPECT_THROW(fcl_geometry(sheet, MeshCollisionModel::kConvexHull), std::invalid_argument);
}
