// io::read_triangle_mesh: real meshes nobody here made (Debian's assimp-testmodels and
// opencv-doc), the scale, and bad files.
#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "shape/mesh_fixtures.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/io/mesh_file.hpp"
#include "ugrasp/shape/any_shape.hpp"

using namespace ugrasp;
using namespace ugrasp::test;
using io::read_triangle_mesh;

namespace {

std::string temp_file(const std::string& name, const std::string& contents) {
  const std::string path = ::testing::TempDir() + "/ugrasp_io_mesh_" + name;
  std::ofstream(path, std::ios::binary) << contents;
  return path;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Real meshes nobody here made (Debian's assimp-testmodels and opencv-doc)

TEST(MeshFiles, UnitCubes) {
  for (const std::string f : {"/OBJ/box.obj", "/PLY/cube.ply", "/OFF/Cube.off"}) {
    SCOPED_TRACE(f);
    const TriangleMesh m = read_triangle_mesh(kAssimpModels + f);
    EXPECT_EQ(m.num_triangles(), 12u);
    EXPECT_EQ(m.vertices().size(), 8u);
    EXPECT_TRUE(m.report().closed());
    EXPECT_EQ(m.report().patches, 1u);
    EXPECT_EQ(m.report().degenerate_triangles, 0u);
    const Vec3 size = m.bounding_box().sizes();
    EXPECT_NEAR(m.area(), 6 * size.x() * size.x(), 1e-6);
    EXPECT_NEAR(m.volume(), size.prod(), 1e-6);  // outward after orientation
    EXPECT_GT(m.volume(), 0.0);
    EXPECT_EQ(describe(AnyShape(m)), "mesh:" + kAssimpModels + f);
  }
  const TriangleMesh box = read_triangle_mesh(kAssimpModels + "/OBJ/box.obj");
  EXPECT_TRUE(box.bounding_box().sizes().isApprox(Vec3(1, 1, 1)));
}

TEST(MeshFiles, DuckIsClosedAndScales) {
  const std::string path = kAssimpModels + "/Collada/duck.dae";
  const TriangleMesh duck = read_triangle_mesh(path);
  EXPECT_EQ(duck.num_triangles(), 4212u);
  EXPECT_TRUE(duck.report().closed()) << duck.report().summary();
  EXPECT_EQ(duck.report().patches, 1u);
  EXPECT_GT(duck.volume(), 0.0);
  const TriangleMesh small = read_triangle_mesh(path, 0.001);
  EXPECT_NEAR(small.area(), duck.area() * 1e-6, duck.area() * 1e-15);
  EXPECT_NEAR(small.bounding_radius(), duck.bounding_radius() * 1e-3, 1e-12);
  EXPECT_EQ(small.scale(), 0.001);
  EXPECT_EQ(describe(AnyShape(small)), "mesh:" + path + ",0.001");
}

TEST(MeshFiles, OpenMeshes) {
  const TriangleMesh spider = read_triangle_mesh(kAssimpModels + "/STL/Spider_binary.stl");
  EXPECT_EQ(spider.report().input_triangles, 1368u);
  EXPECT_FALSE(spider.report().closed());
  EXPECT_GT(spider.report().patches, 10u);  // 18 parts (docs/design.md "Dependencies")
  const TriangleMesh wuson = read_triangle_mesh(kAssimpModels + "/OFF/Wuson.off");
  EXPECT_EQ(wuson.report().input_triangles, 3732u);
  EXPECT_EQ(wuson.report().input_vertices, 3205u);
  const TriangleMesh bunny = read_triangle_mesh(kOpenCvBunny);
  EXPECT_EQ(bunny.report().input_triangles, 3851u);
  EXPECT_EQ(bunny.report().input_vertices, 1889u);
  EXPECT_FALSE(bunny.report().closed());
  EXPECT_GT(bunny.report().boundary_edges, 0u);
  // The Stanford bunny is ~15 cm long in this file (metres).
  EXPECT_NEAR(bunny.bounding_box().sizes().maxCoeff(), 0.155, 0.01);
  // Mostly outward after orientation: the enclosed volume is positive.
  EXPECT_GT(bunny.volume(), 0.0);
  for (const TriangleMesh* m : {&spider, &wuson, &bunny}) {
    EXPECT_GT(m->area(), 0.0);
    EXPECT_EQ(m->report().triangles + m->report().degenerate_triangles,
              m->report().input_triangles);
  }
}

// ---------------------------------------------------------------------------------------------
// Bad files: InputError naming the file

TEST(MeshFiles, BadFilesThrowNamingTheFile) {
  auto expect_input_error = [](const std::string& path, const std::string& what) {
    try {
      read_triangle_mesh(path);
      ADD_FAILURE() << path << " loaded";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(path + ": ", 0), 0u) << m;
      EXPECT_NE(m.find(what), std::string::npos) << m;
    }
  };
  expect_input_error("/nonexistent/horse.stl", "not found");
  expect_input_error(temp_file("empty.stl", ""), "empty");
  expect_input_error(::testing::TempDir(), "not a regular file");
  expect_input_error(temp_file("lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n"),
                     "no triangles");
  expect_input_error(temp_file("points.ply",
                               "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                               "property float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n"),
                     "no");
  expect_input_error(temp_file("garbage.stl", "this is not a mesh at all\n"), "");
  expect_input_error(temp_file("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n"), "non-finite");
  EXPECT_THROW(read_triangle_mesh(kAssimpModels + "/OBJ/box.obj", -1.0), std::invalid_argument);
}

TEST(MeshFiles, ScaleIsRecordedAndCheckedByTheConstructorToo) {
  const TriangleMesh m({{0, 0, 0}, {2, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}, "tri", {}, 0.5);
  EXPECT_EQ(m.scale(), 0.5);
  EXPECT_EQ(m.scaled(4.0).scale(), 2.0);
  EXPECT_THROW(TriangleMesh({{0, 0, 0}, {2, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}, "tri", {}, 0.0),
               std::invalid_argument);
}
