// Every shipped shape models ugrasp::Shape, and the concept's generic code instantiates for each
// (explicit instantiation, as Sophus does for its groups), so a change that breaks one shape
// breaks the build here, not in a later stage.
#include <gtest/gtest.h>

#include "ugrasp/io/mesh_file.hpp"
#include "ugrasp/shape/any_shape.hpp"

namespace ugrasp {

static_assert(Shape<Sphere>);
static_assert(Shape<Cylinder>);
static_assert(Shape<Box>);
static_assert(Shape<TriangleMesh>);
static_assert(!Shape<int>);
static_assert(!Shape<Vec3>);

template SurfacePoint sample_visible<Sphere>(const Sphere&, const Vec3&, Rng&, int);
template SurfacePoint sample_visible<Cylinder>(const Cylinder&, const Vec3&, Rng&, int);
template SurfacePoint sample_visible<Box>(const Box&, const Vec3&, Rng&, int);
template SurfacePoint sample_visible<TriangleMesh>(const TriangleMesh&, const Vec3&, Rng&, int);

}  // namespace ugrasp

using namespace ugrasp;

TEST(ShapeConcept, EveryAlternativeAnswersThroughAnyShape) {
  // Through std::visit, each alternative gives finite answers on its own surface.
  const std::vector<AnyShape> shapes{Sphere(0.02), Cylinder(0.014, 0.1), Box(0.055, 0.035, 0.085),
                                     io::read_triangle_mesh(UGRASP_DATA_DIR "/objects/horse.obj")};
  Rng rng(1);
  for (const AnyShape& shape : shapes) {
    std::visit(
        [&](const auto& s) {
          for (int i = 0; i < 100; ++i) {
            const SurfacePoint p = s.sample_surface(rng);
            EXPECT_LT((s.closest(p.point).point - p.point).norm(), 1e-12) << describe(shape);
            const Vec3 eye = p.point + 0.3 * p.normal;  // p faces this viewpoint
            EXPECT_TRUE(s.closest_visible(p.point, eye).found);
            EXPECT_LE(p.point.norm(), s.bounding_radius() + 1e-12);
            EXPECT_TRUE(s.bounding_box().exteriorDistance(p.point) < 1e-12);
          }
          EXPECT_GT(s.area(), 0.0);
        },
        shape);
  }
}
