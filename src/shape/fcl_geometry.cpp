// Shape models -> FCL geometry (see include/ugrasp/shape/fcl_geometry.hpp).
#include "ugrasp/shape/fcl_geometry.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/geometric_shape_to_BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>

#include <stdexcept>

namespace ugrasp {

namespace {

using Model = fcl::BVHModel<fcl::OBBRSSd>;

std::shared_ptr<Model> triangle_model(const TriangleMesh& mesh) {
  std::vector<fcl::Vector3d> vertices(mesh.vertices().begin(), mesh.vertices().end());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.num_triangles());
  for (const auto& t : mesh.triangles()) triangles.emplace_back(t[0], t[1], t[2]);
  auto model = std::make_shared<Model>();
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  model->addSubModel(vertices, triangles);
  model->endModel();
  model->computeLocalAABB();
  return model;
}

std::shared_ptr<fcl::Convexd> convex_model(const TriangleMesh& mesh) {
  const TriangleMesh hull = mesh.convex_hull();
  auto vertices =
      std::make_shared<std::vector<fcl::Vector3d>>(hull.vertices().begin(), hull.vertices().end());
  auto faces = std::make_shared<std::vector<int>>();
  faces->reserve(4 * hull.num_triangles());
  for (const auto& t : hull.triangles()) faces->insert(faces->end(), {3, t[0], t[1], t[2]});
  auto convex =
      std::make_shared<fcl::Convexd>(vertices, static_cast<int>(hull.num_triangles()), faces);
  convex->computeLocalAABB();
  return convex;
}

}  // namespace

FclGeometry fcl_geometry(const Sphere& sphere) {
  auto g = std::make_shared<fcl::Sphered>(sphere.radius());
  g->computeLocalAABB();
  return g;
}

FclGeometry fcl_geometry(const Cylinder& cylinder) {
  auto g = std::make_shared<fcl::Cylinderd>(cylinder.radius(), cylinder.height());
  g->computeLocalAABB();
  return g;
}

FclGeometry fcl_geometry(const Box& box) {
  const Vec3 s = box.sides();
  auto g = std::make_shared<fcl::Boxd>(s.x(), s.y(), s.z());
  g->computeLocalAABB();
  return g;
}

FclGeometry fcl_geometry(const TriangleMesh& mesh, MeshCollisionModel model) {
  if (model == MeshCollisionModel::kConvexHull) return convex_model(mesh);
  return triangle_model(mesh);
}

FclGeometry fcl_geometry(const AnyShape& shape, MeshCollisionModel model) {
  return std::visit(
      [model](const auto& s) -> FclGeometry {
        if constexpr (std::is_same_v<std::decay_t<decltype(s)>, TriangleMesh>) {
          return fcl_geometry(s, model);
        } else {
          return fcl_geometry(s);
        }
      },
      shape);
}

FclGeometry fcl_triangle_model(const AnyShape& shape, int segments) {
  if (segments < 3) throw std::invalid_argument("fcl_triangle_model: segments must be >= 3");
  const auto seg = static_cast<unsigned>(segments);
  const fcl::Transform3d identity = fcl::Transform3d::Identity();
  return std::visit(
      [&](const auto& s) -> FclGeometry {
        using S = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<S, TriangleMesh>) {
          return triangle_model(s);
        } else {
          auto model = std::make_shared<Model>();
          if constexpr (std::is_same_v<S, Sphere>) {
            fcl::generateBVHModel(*model, fcl::Sphered(s.radius()), identity, seg,
                                  std::max(2u, seg / 2));
          } else if constexpr (std::is_same_v<S, Cylinder>) {
            fcl::generateBVHModel(*model, fcl::Cylinderd(s.radius(), s.height()), identity, seg,
                                  1u);
          } else {
            const Vec3 sides = s.sides();
            fcl::generateBVHModel(*model, fcl::Boxd(sides.x(), sides.y(), sides.z()), identity);
          }
          model->computeLocalAABB();
          return model;
        }
      },
      shape);
}

}  // namespace ugrasp
