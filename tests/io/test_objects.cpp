// Object files and shape SPECs: the four bundled objects, every SPEC kind, and every bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "io/io_test_util.hpp"
#include "ugrasp/io/object_file.hpp"
#include "ugrasp/io/shape_spec.hpp"

namespace ugrasp {
namespace {

using test::input_error_of;
using test::ScratchDir;
using test::write_bytes;
using ::testing::HasSubstr;

const std::string kObjects = UGRASP_DATA_DIR "/objects/";

TEST(Objects, Ball) {
  const io::ObjectModel m = io::load_object_file(kObjects + "ball.yaml");
  EXPECT_EQ(m.name, "ball");
  ASSERT_TRUE(std::holds_alternative<Sphere>(m.shape));
  EXPECT_EQ(std::get<Sphere>(m.shape).radius(), 0.02);  // "4cm diameter" (Fig. 9)
  EXPECT_EQ(m.texture.patches.size(), 1u);
}

TEST(Objects, GlueStick) {
  const io::ObjectModel m = io::load_object_file(kObjects + "glue_stick.yaml");
  ASSERT_TRUE(std::holds_alternative<Cylinder>(m.shape));
  const auto& c = std::get<Cylinder>(m.shape);
  EXPECT_EQ(c.radius(), 0.014);
  EXPECT_EQ(c.height(), 0.1);
  // The checker covers the +x side only (Sec. 5.3.2), not the caps or the back.
  ASSERT_EQ(m.texture.patches.size(), 1u);
  const io::TexturePatch& p = m.texture.patches[0];
  EXPECT_EQ(p.pattern, "checker");
  EXPECT_TRUE(p.covers(Vec3::UnitX()));
  EXPECT_TRUE(p.covers(Vec3(std::cos(0.9), std::sin(0.9), 0)));   // 52 degrees round
  EXPECT_FALSE(p.covers(Vec3(std::cos(1.2), std::sin(1.2), 0)));  // 69 degrees round
  EXPECT_FALSE(p.covers(Vec3::UnitZ()));
  EXPECT_FALSE(p.covers(-Vec3::UnitX()));
}

TEST(Objects, Box) {
  const io::ObjectModel m = io::load_object_file(kObjects + "box.yaml");
  ASSERT_TRUE(std::holds_alternative<Box>(m.shape));
  EXPECT_EQ(std::get<Box>(m.shape).sides(), Vec3(0.055, 0.035, 0.085));
  EXPECT_EQ(describe(m.shape), "box:0.055,0.035,0.085");
}

TEST(Objects, HorseMeshIsClosedOrientedAndToySized) {
  const io::ObjectModel m = io::load_object_file(kObjects + "horse.yaml");
  ASSERT_TRUE(std::holds_alternative<TriangleMesh>(m.shape));
  const auto& mesh = std::get<TriangleMesh>(m.shape);
  EXPECT_EQ(mesh.num_triangles(), 152u);  // Fig. 3: "a mesh with 152 triangles"
  EXPECT_TRUE(mesh.report().closed());
  EXPECT_EQ(mesh.report().flipped_triangles, 0u);  // authored with outward winding
  EXPECT_EQ(mesh.report().degenerate_triangles, 0u);
  EXPECT_EQ(mesh.report().patches, 1u);
  const Vec3 size = mesh.bounding_box().sizes();
  EXPECT_NEAR(size.x(), 0.0697, 1e-4);  // nose to tail
  EXPECT_NEAR(size.y(), 0.0200, 1e-4);  // body thickness
  EXPECT_NEAR(size.z(), 0.0508, 1e-4);  // hoof to ear
  EXPECT_LT(mesh.bounding_box().center().norm(), 1e-6);
  EXPECT_NEAR(mesh.volume(), 14.24e-6, 0.01e-6);  // as generate_horse.py reports
}

TEST(ShapeSpec, InlineKinds) {
  const AnyShape b = io::load_shape("box:0.055,0.035,0.085");
  EXPECT_EQ(std::get<Box>(b).sides(), Vec3(0.055, 0.035, 0.085));
  const AnyShape c = io::load_shape("cylinder:0.011,0.09");
  EXPECT_EQ(std::get<Cylinder>(c).radius(), 0.011);
  EXPECT_EQ(std::get<Cylinder>(c).height(), 0.09);
  EXPECT_EQ(std::get<Sphere>(io::load_shape("sphere:2e-2")).radius(), 0.02);
  EXPECT_EQ(std::get<Sphere>(io::load_shape("SPHERE:0.5")).radius(), 0.5);
  const AnyShape m = io::load_shape("mesh:" + kObjects + "horse.obj");
  EXPECT_EQ(std::get<TriangleMesh>(m).num_triangles(), 152u);
  const AnyShape m2 = io::load_shape("mesh:" + kObjects + "horse.obj,2");
  EXPECT_NEAR(std::get<TriangleMesh>(m2).bounding_box().sizes().x(), 2 * 0.0697, 2e-4);
  EXPECT_EQ(kind_name(io::load_shape(kObjects + "glue_stick.yaml")), "cylinder");
  EXPECT_TRUE(io::is_object_file_spec("data/objects/x.YML"));
  EXPECT_FALSE(io::is_object_file_spec("mesh:x.yaml"));
}

TEST(ShapeSpec, MeshFromADebianPackage) {
  const std::string path = "/usr/share/assimp/models/OBJ/box.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not installed (assimp-testmodels)";
  const AnyShape m = io::load_shape("mesh:" + path + ",0.01");
  EXPECT_EQ(std::get<TriangleMesh>(m).num_triangles(), 12u);
}

TEST(BadInput, UnknownSpec) {
  EXPECT_THAT(
      input_error_of([] { io::load_shape("cone:0.1,0.2", "--shape"); }),
      HasSubstr("--shape 'cone:0.1,0.2': unknown shape kind 'cone' (expected box:SX,SY,SZ"));
  EXPECT_THAT(input_error_of([] { io::load_shape("ball", "--shape"); }),
              HasSubstr("--shape 'ball': not a shape spec"));
  EXPECT_THAT(input_error_of([] { io::load_shape("", "--shape"); }),
              HasSubstr("--shape: empty shape spec"));
}

TEST(BadInput, SpecWrongCountOrNotANumber) {
  EXPECT_THAT(input_error_of([] { io::load_shape("box:0.05,0.03", "--shape"); }),
              HasSubstr("--shape 'box:0.05,0.03': expected 3 comma-separated numbers, got 2"));
  EXPECT_THAT(input_error_of([] { io::load_shape("cylinder:0.01", "--shape"); }),
              HasSubstr("expected 2 comma-separated numbers, got 1"));
  EXPECT_THAT(input_error_of([] { io::load_shape("sphere:abc"); }),
              HasSubstr("value 1 ('abc') is not a number"));
  EXPECT_THAT(input_error_of([] { io::load_shape("sphere:"); }), HasSubstr("is not a number"));
}

TEST(BadInput, NonPositiveDimensions) {
  EXPECT_THAT(input_error_of([] { io::load_shape("box:0.05,-0.03,0.08", "--shape"); }),
              HasSubstr("--shape 'box:0.05,-0.03,0.08': box side SY must be a positive length in "
                        "metres (got -0.03)"));
  EXPECT_THAT(input_error_of([] { io::load_shape("cylinder:0.01,0"); }),
              HasSubstr("cylinder height H must be a positive length"));
  EXPECT_THAT(input_error_of([] { io::load_shape("sphere:0"); }),
              HasSubstr("sphere radius R must be a positive length in metres (got 0)"));
  EXPECT_THAT(input_error_of([] { io::load_shape("sphere:1e999"); }), HasSubstr("sphere:1e999"));
  EXPECT_THAT(input_error_of([] { io::load_shape("mesh:" + kObjects + "horse.obj,-1"); }),
              HasSubstr("mesh SCALE must be a positive number (got -1)"));
}

TEST(BadInput, MissingFiles) {
  EXPECT_THAT(input_error_of([] { io::load_shape("mesh:/no/such/horse.stl", "--shape"); }),
              HasSubstr("--shape 'mesh:/no/such/horse.stl': mesh file '/no/such/horse.stl' does "
                        "not exist"));
  EXPECT_THAT(input_error_of([] { io::load_shape("/no/such/object.yaml", "--shape"); }),
              HasSubstr("--shape: /no/such/object.yaml: no such file"));
  EXPECT_THAT(input_error_of([] { io::load_shape("mesh:", "--shape"); }),
              HasSubstr("mesh needs a file path"));
}

TEST(BadInput, MeshWithNoTriangles) {
  ScratchDir dir("objects");
  const std::string obj = dir.file("points.obj");
  write_bytes(obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  const std::string msg = input_error_of([&] { io::load_shape("mesh:" + obj, "--shape"); });
  EXPECT_THAT(msg, HasSubstr("--shape 'mesh:" + obj + "'"));
  EXPECT_THAT(msg, HasSubstr(obj));
  write_bytes(dir.file("o.yaml"),
              "format: ugrasp.object/1\nname: o\nshape: {type: mesh, file: points.obj}\n");
  EXPECT_THAT(input_error_of([&] { io::load_object_file(dir.file("o.yaml")); }),
              HasSubstr("line 3: 'shape.file' cannot be used: "));
}

std::string object_error(const std::string& yaml) {
  ScratchDir dir("objects");
  const std::string path = dir.file("obj.yaml");
  write_bytes(path, yaml);
  return input_error_of([&] { io::load_object_file(path); });
}

const std::string kHead = "format: ugrasp.object/1\nname: thing\n";

TEST(BadInput, ObjectFileUnknownKeys) {
  EXPECT_THAT(object_error(kHead + "shape: {type: sphere, radius: 0.02}\ncolour: red\n"),
              HasSubstr("obj.yaml: line 4: unknown key 'colour' (allowed: format, name, "
                        "description, shape, texture)"));
  EXPECT_THAT(object_error(kHead + "shape: {type: sphere, radius: 0.02, height: 1}\n"),
              HasSubstr("line 3: unknown key 'shape.height' (allowed: type, radius)"));
  EXPECT_THAT(object_error(kHead + "shape: {type: sphere, radius: 0.02}\ntexture:\n  patches:\n"
                                   "    - {pattern: checker, size: 2}\n"),
              HasSubstr("line 6: unknown key 'texture.patches[0].size'"));
}

TEST(BadInput, ObjectFileBadValues) {
  EXPECT_THAT(object_error("format: ugrasp.object/2\nname: x\nshape: {type: sphere, radius: 1}\n"),
              HasSubstr("line 1: 'format' is 'ugrasp.object/2', expected 'ugrasp.object/1'"));
  EXPECT_THAT(object_error("format: ugrasp.object/1\nshape: {type: sphere, radius: 1}\n"),
              HasSubstr("'name' is missing"));
  EXPECT_THAT(object_error(kHead), HasSubstr("'shape' is missing"));
  EXPECT_THAT(object_error(kHead + "shape: {type: cone, radius: 1}\n"),
              HasSubstr("line 3: 'shape.type' is 'cone', expected one of box, cylinder, sphere, "
                        "mesh"));
  EXPECT_THAT(object_error(kHead + "shape: {type: sphere, radius: -0.02}\n"),
              HasSubstr("line 3: 'shape.radius' must be a positive length in metres"));
  EXPECT_THAT(object_error(kHead + "shape: {type: cylinder, radius: 0.01}\n"),
              HasSubstr("'shape.height' is missing"));
  EXPECT_THAT(object_error(kHead + "shape: {type: box, size: [0.1, 0, 0.1]}\n"),
              HasSubstr("'shape.size[1]' must be a positive length"));
  EXPECT_THAT(object_error(kHead + "shape: {type: box, size: [0.1, 0.1]}\n"),
              HasSubstr("'shape.size' must be a list of 3 numbers"));
  EXPECT_THAT(object_error(kHead + "shape: {type: sphere, radius: big}\n"),
              HasSubstr("'shape.radius' must be a number (got 'big')"));
  EXPECT_THAT(object_error(kHead + "shape: {type: mesh, file: nothere.obj}\n"),
              HasSubstr("'shape.file' names '"));
  EXPECT_THAT(
      object_error(kHead + "shape: {type: sphere, radius: 1}\ntexture: {color: [1, 2, 0]}\n"),
      HasSubstr("line 4: 'texture.color' must be an RGB triple with components in [0, 1]"));
  EXPECT_THAT(object_error(kHead + "shape: {type: sphere, radius: 1}\n"
                                   "texture: {patches: [{pattern: dots}]}\n"),
              HasSubstr("'texture.patches[0].pattern' is 'dots', expected checker"));
  EXPECT_THAT(object_error(kHead + "shape: {type: sphere, radius: 1}\n"
                                   "texture: {patches: [{pattern: noise, angle: 200}]}\n"),
              HasSubstr("'texture.patches[0].angle' must be in (0, 180] degrees"));
}

TEST(BadInput, ObjectFileMalformedYaml) {
  EXPECT_THAT(object_error(kHead + "shape: {type: sphere, radius: 0.02\n"),
              HasSubstr("YAML syntax error"));
  EXPECT_THAT(object_error("- just\n- a list\n"), HasSubstr("the file must be a YAML mapping"));
  EXPECT_THAT(object_error(""), HasSubstr("the file must be a YAML mapping"));
}

}  // namespace
}  // namespace ugrasp
