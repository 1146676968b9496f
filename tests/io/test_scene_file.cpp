// Scene files: the bundled scene, the writer's round trip, every kind of bad input, and a
// corruption sweep.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "io/io_test_util.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/io/scene_file.hpp"
#include "ugrasp/io/shape_spec.hpp"

namespace ugrasp {
namespace {

using test::input_error_of;
using test::ScratchDir;
using test::write_bytes;
using ::testing::HasSubstr;
using ::testing::StartsWith;

const std::string kData = UGRASP_DATA_DIR;
const std::string kBundled = kData + "/scenes/box_front.yaml";
// Where the in-memory scenes below pretend to live: their relative paths resolve from here.
const std::string kFake = kData + "/scenes/t.yaml";

std::string normal(const std::string& p) {
  return std::filesystem::path(p).lexically_normal().string();
}

// The first field in which two scenes differ ("" when equal), compared exactly.
std::string pose_difference(const Pose& a, const Pose& b) {
  if (a.translation != b.translation) return "position";
  if (a.rotation.coeffs() != b.rotation.coeffs()) return "orientation";
  return "";
}
std::string box_difference(const io::SceneBox& a, const io::SceneBox& b) {
  if (a.name != b.name) return "name";
  if (a.size != b.size) return "size";
  return pose_difference(a.pose, b.pose);
}
std::string scene_difference(const io::Scene& a, const io::Scene& b) {
  if (a.path != b.path) return "path";
  if (a.robot != b.robot) return "robot";
  if (a.arm != b.arm) return "arm";
  if (a.start_joints != b.start_joints) return "start_joints";
  if (const std::string d = box_difference(a.table, b.table); !d.empty()) return "table." + d;
  if (a.obstacles.size() != b.obstacles.size()) return "obstacles";
  for (std::size_t i = 0; i < a.obstacles.size(); ++i)
    if (const std::string d = box_difference(a.obstacles[i], b.obstacles[i]); !d.empty())
      return "obstacles[" + std::to_string(i) + "]." + d;
  if (a.object != b.object) return "object";
  if (a.camera.has_value() != b.camera.has_value()) return "camera";
  if (a.camera) {
    const io::SceneCamera &ca = *a.camera, &cb = *b.camera;
    if (ca.calibration != cb.calibration) return "camera.calibration";
    if (ca.left_image != cb.left_image || ca.right_image != cb.right_image) return "camera.images";
    if (ca.roi != cb.roi) return "camera.roi";
    if (ca.left_pose.has_value() != cb.left_pose.has_value()) return "camera.left_pose";
    if (ca.left_pose)
      if (const std::string d = pose_difference(*ca.left_pose, *cb.left_pose); !d.empty())
        return "camera.left_pose." + d;
    if (ca.head_joints != cb.head_joints) return "camera.head_joints";
  }
  if (a.truth.has_value() != b.truth.has_value()) return "truth";
  if (a.truth)
    if (const std::string d = pose_difference(*a.truth, *b.truth); !d.empty()) return "truth." + d;
  return "";
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SceneFile, BundledBoxFront) {
  const io::Scene s = io::load_scene_file(kBundled);
  EXPECT_EQ(s.path, kBundled);
  EXPECT_EQ(s.robot, normal(kData + "/robots/icub.yaml"));
  EXPECT_EQ(s.arm, "right");
  EXPECT_EQ(s.start_joints, (std::vector<double>{0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0}));
  EXPECT_EQ(s.table.name, "table");
  EXPECT_EQ(s.table.pose.translation, Vec3(-0.45, 0.0, -0.165));
  EXPECT_EQ(s.table.pose.rotation.coeffs(), Quat::Identity().coeffs());
  EXPECT_EQ(s.table.size, Vec3(0.6, 1.2, 0.03));
  EXPECT_TRUE(s.obstacles.empty());
  EXPECT_EQ(s.object, normal(kData + "/objects/box.yaml"));
  EXPECT_FALSE(s.camera.has_value());
  ASSERT_TRUE(s.truth.has_value());
  EXPECT_EQ(s.truth->translation, Vec3(-0.30, 0.10, -0.1075));
  EXPECT_EQ(s.truth->rotation.coeffs(), Quat::Identity().coeffs());

  // The truth is physically consistent: the box stands on the table top, inside its outline, in
  // front of the robot (x < 0) on the right arm's side (y > 0).
  const AnyShape shape = io::load_shape(s.object);
  ASSERT_TRUE(std::holds_alternative<Box>(shape));
  const Vec3 sides = std::get<Box>(shape).sides();
  EXPECT_EQ(sides, Vec3(0.055, 0.035, 0.085));
  const double table_top = s.table.pose.translation.z() + s.table.size.z() / 2;
  EXPECT_NEAR(table_top, -0.15, 1e-15);
  EXPECT_NEAR(s.truth->translation.z() - sides.z() / 2, table_top, 1e-15);
  for (int i = 0; i < 2; ++i)
    EXPECT_LE(std::abs(s.truth->translation[i] - s.table.pose.translation[i]) + sides[i] / 2,
              s.table.size[i] / 2);
  EXPECT_LT(s.truth->translation.x() + sides.x() / 2, 0.0);
  EXPECT_GT(s.truth->translation.y(), 0.0);
}

// A scene with every key, to cover the writer and the reader's optional parts.
std::string full_scene_text(bool with_head_joints) {
  std::string t =
      "format: ugrasp.scene/1\n"
      "robot: ../robots/icub.yaml\n"
      "arm: left\n"
      "start_joints: [0.1, -0.2, 0.3, -0.52, 0.52, 0, 0.79, 0, 0, 0]\n"
      "table: {position: [-0.45, 0.0, -0.165], size: [0.6, 1.2, 0.03]}\n"
      "obstacles:\n"
      "  - {name: shelf, position: [-0.5, 0.4, 0.1], orientation: [2, 0, 0, 2], size: [0.2, 0.3, "
      "0.02]}\n"
      "  - {position: [-0.3, -0.3, 0], orientation: [0.3, 0.1, -0.7, 0.2], size: [0.05, 0.05, "
      "0.3]}\n"
      "object: mesh:../objects/horse.obj,1.5\n"
      "camera:\n"
      "  calibration: rec/calib.yaml\n"
      "  images: {left: rec/left.png, right: /abs/right.png}\n"
      "  roi: [10, 20, 300, 200]\n";
  t += with_head_joints
           ? "  head_joints: [0, 0, 0, -0.4, 0, 0.1, -0.2, 0.05, 0.1]\n"
           : "  left_pose: {position: [-0.05, 0.034, 0.35], orientation: [0.1, 0.7, -0.7, 0.1]}\n";
  t += "truth: {position: [-0.3, 0.1, -0.1075], orientation: [0.9, 0, 0, 0.43589]}\n";
  return t;
}

TEST(SceneFile, FullSceneValues) {
  const io::Scene s = io::parse_scene(full_scene_text(false), kFake);
  EXPECT_EQ(s.arm, "left");
  EXPECT_EQ(s.table.pose.rotation.coeffs(), Quat::Identity().coeffs());  // default orientation
  ASSERT_EQ(s.obstacles.size(), 2u);
  EXPECT_EQ(s.obstacles[0].name, "shelf");
  EXPECT_EQ(s.obstacles[1].name, "obstacles[1]");  // unnamed
  // [2, 0, 0, 2] is normalised to a 90-degree turn about z.
  EXPECT_NEAR(s.obstacles[0].pose.rotation.w(), std::sqrt(0.5), 2.3e-16);
  EXPECT_NEAR(s.obstacles[0].pose.rotation.z(), std::sqrt(0.5), 2.3e-16);
  EXPECT_NEAR(s.obstacles[1].pose.rotation.norm(), 1.0, 1e-15);
  EXPECT_EQ(s.obstacles[1].size, Vec3(0.05, 0.05, 0.3));
  EXPECT_EQ(s.object, "mesh:" + normal(kData + "/objects/horse.obj") + ",1.5");
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_EQ(s.camera->calibration, normal(kData + "/scenes/rec/calib.yaml"));
  EXPECT_EQ(s.camera->left_image, normal(kData + "/scenes/rec/left.png"));
  EXPECT_EQ(s.camera->right_image, "/abs/right.png");  // absolute paths stay
  EXPECT_EQ(s.camera->roi, (std::array<int, 4>{10, 20, 300, 200}));
  ASSERT_TRUE(s.camera->left_pose.has_value());
  EXPECT_EQ(s.camera->left_pose->translation, Vec3(-0.05, 0.034, 0.35));
  EXPECT_TRUE(s.camera->head_joints.empty());
  ASSERT_TRUE(s.truth.has_value());
  EXPECT_NEAR(s.truth->rotation.norm(), 1.0, 1e-15);

  const io::Scene h = io::parse_scene(full_scene_text(true), kFake);
  ASSERT_TRUE(h.camera.has_value());
  EXPECT_FALSE(h.camera->left_pose.has_value());
  EXPECT_EQ(h.camera->head_joints.size(), 9u);
  EXPECT_EQ(h.camera->head_joints[3], -0.4);
}

TEST(SceneFile, WriterRoundTripsExactly) {
  std::vector<io::Scene> scenes = {io::load_scene_file(kBundled),
                                   io::parse_scene(full_scene_text(false), kFake),
                                   io::parse_scene(full_scene_text(true), kFake)};
  // Numbers that have no short decimal form, and a quaternion the reader had to normalise.
  io::Scene odd = scenes[1];
  odd.start_joints = {1.0 / 3.0, -2.0 / 7.0, 1e-300, -0.0, 12345.678901234567};
  odd.table.pose.translation = Vec3(0.1 + 0.2, std::nextafter(1.0, 2.0), -1e-17);
  scenes.push_back(io::parse_scene(io::scene_yaml(odd), odd.path));
  EXPECT_EQ(scenes.back().start_joints, odd.start_joints);
  EXPECT_EQ(scenes.back().table.pose.translation, odd.table.pose.translation);

  for (const io::Scene& s : scenes) {
    const std::string text = io::scene_yaml(s);
    const io::Scene back = io::parse_scene(text, s.path);
    EXPECT_EQ(scene_difference(s, back), "") << text;
    EXPECT_EQ(io::scene_yaml(back), text);  // and the text is stable
  }
  // The comparison is not vacuous: a change in the last bit of one number is found.
  io::Scene changed = scenes[0];
  changed.truth->translation.x() = std::nextafter(changed.truth->translation.x(), 0.0);
  EXPECT_EQ(scene_difference(scenes[0], changed), "truth.position");
  io::Scene changed_joints = scenes[2];
  changed_joints.start_joints.back() += 1e-12;
  EXPECT_EQ(scene_difference(scenes[2], changed_joints), "start_joints");

  // The bundled file's text is what the writer produces from it, up to comments and layout.
  const std::string written = io::scene_yaml(scenes[0]);
  EXPECT_THAT(written, HasSubstr("robot: ../robots/icub.yaml\n"));
  EXPECT_THAT(written, HasSubstr("object: ../objects/box.yaml\n"));
  EXPECT_THAT(written, HasSubstr("table: {position: [-0.45, 0, -0.165], orientation: [1, 0, 0, "
                                 "0], size: [0.6, 1.2, 0.03]}\n"));
  EXPECT_THAT(written, HasSubstr("truth: {position: [-0.3, 0.1, -0.1075]"));
  // Absolute paths outside the scene's top-level directory stay absolute.
  EXPECT_THAT(io::scene_yaml(scenes[1]),
              HasSubstr("images: {left: rec/left.png, right: /abs/right.png}\n"));
}

TEST(SceneFile, WrittenElsewherePathsStillResolve) {
  // A tool writing a scene into another directory sets the new path: the written relative
  // paths lead to the same files.
  ScratchDir dir("scene");
  io::Scene s = io::load_scene_file(kBundled);
  const std::string bundled_robot = s.robot, bundled_object = s.object;
  s.path = dir.file("moved.yaml");
  const std::string text = io::scene_yaml(s);
  write_bytes(s.path, text);
  // Written relative when the two directories share a top-level directory, else absolute.
  const auto top = [](const std::filesystem::path& p) {
    return *std::filesystem::absolute(p).relative_path().begin();
  };
  if (top(dir.path()) != top(kData))
    EXPECT_THAT(text, HasSubstr("robot: " + bundled_robot + "\n"));
  else
    EXPECT_THAT(text, HasSubstr("robot: ../"));
  const io::Scene back = io::load_scene_file(s.path);
  EXPECT_EQ(std::filesystem::weakly_canonical(back.robot),
            std::filesystem::weakly_canonical(bundled_robot));
  EXPECT_EQ(std::filesystem::weakly_canonical(back.object),
            std::filesystem::weakly_canonical(bundled_object));
  EXPECT_EQ(back.table.size, Vec3(0.6, 1.2, 0.03));

  // A relative scene path (the usual command line) resolves relative to the working directory.
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(kData);
  const io::Scene rel = io::load_scene_file("scenes/box_front.yaml");
  const io::Scene rel_back = io::parse_scene(io::scene_yaml(rel), rel.path);
  std::filesystem::current_path(cwd);
  EXPECT_EQ(rel.robot, "robots/icub.yaml");
  EXPECT_EQ(rel.object, "objects/box.yaml");
  EXPECT_EQ(scene_difference(rel, rel_back), "");
}

// The bundled scene with one line replaced (or removed: replacement ""), and the message that
// must result.
struct BadCase {
  std::string line_start;   // the first line starting with this is replaced
  std::string replacement;  // "" removes the line
  std::string message;      // expected after "t.yaml: "
};

std::string edited(const std::string& text, const BadCase& c) {
  std::istringstream in(text);
  std::string out, line;
  bool done = false;
  while (std::getline(in, line)) {
    if (!done && line.rfind(c.line_start, 0) == 0) {
      done = true;
      if (!c.replacement.empty()) out += c.replacement + "\n";
      continue;
    }
    out += line + "\n";
  }
  EXPECT_TRUE(done) << "no line starts with '" << c.line_start << "'";
  return out;
}

// Line numbers below are of the bundled file edited in place (format: is line 6).
TEST(SceneFile, BadInputNamesFileLineAndKey) {
  const std::string good = read_all(kBundled);
  ASSERT_NO_THROW(io::parse_scene(good, kFake));  // so each failure below is its edit's
  const std::string cam = "camera: {calibration: c.yaml, images: {left: l.png, right: r.png}, ";
  const std::vector<BadCase> cases = {
      {"robot:", "", "'robot' is missing"},
      {"table:", "", "'table' is missing"},
      {"arm:", "", "'arm' is missing"},
      {"format:", "", "'format' is missing (expected 'ugrasp.scene/1')"},
      {"format:", "format: ugrasp.scene/2",
       "line 6: 'format' is 'ugrasp.scene/2', expected 'ugrasp.scene/1'"},
      {"format:", "format: ugrasp.object/1", "line 6: 'format' is 'ugrasp.object/1'"},
      {"obstacles:", "colour: red",
       "line 14: unknown key 'colour' (allowed: format, robot, arm, start_joints, table, "
       "obstacles, object, camera, truth)"},
      {"table:", "table: {position: [-0.45, 0, -0.165], size: [0.6, 1.2, 0.03], colour: red}",
       "line 13: unknown key 'table.colour' (allowed: position, orientation, size)"},
      {"obstacles:", "arm: left", "line 14: duplicate key 'arm'"},
      {"table:", "table: {position: [-0.45, 0, -0.165], size: [.inf, 1.2, 0.03]}",
       "line 13: 'table.size[0]' must be finite (got '.inf')"},
      {"start_joints:", "start_joints: [0, 0, 0, nan, 0, 0, 0, 0, 0, 0]",
       "line 10: 'start_joints[3]' must be finite (got 'nan')"},
      {"start_joints:", "start_joints: [0, 1e999]",
       "line 10: 'start_joints[1]' is out of range (got '1e999')"},
      {"start_joints:", "start_joints: [0, 0.5.1]",
       "line 10: 'start_joints[1]' must be a number (got '0.5.1')"},
      {"start_joints:", "start_joints: 0.5", "line 10: 'start_joints' must be a list"},
      {"table:", "table: {position: [-0.45, 0, -0.165], size: [0.6, 1.2, -0.03]}",
       "line 13: 'table.size[2]' must be a positive length in metres"},
      {"table:", "table: {position: [-0.45, 0, -0.165], size: [0.6, 0, 0.03]}",
       "line 13: 'table.size[1]' must be a positive length in metres"},
      {"table:", "table: {position: [-0.45, 0], size: [0.6, 1.2, 0.03]}",
       "line 13: 'table.position' must be a list of 3 numbers [x, y, z]"},
      {"table:", "table: {size: [0.6, 1.2, 0.03]}", "line 13: 'table.position' is missing"},
      {"table:",
       "table: {position: [-0.45, 0, -0.165], orientation: [0, 0, 0, 0], size: [0.6, 1.2, 0.03]}",
       "line 13: 'table.orientation' must not be the zero quaternion"},
      {"table:",
       "table: {position: [-0.45, 0, -0.165], orientation: [1, 0, 0], size: [0.6, 1.2, 0.03]}",
       "line 13: 'table.orientation' must be a quaternion [w, x, y, z]"},
      {"table:", "table: 5", "line 13: 'table' must be a mapping (position:, orientation:, size:)"},
      {"truth:", "truth: [-0.3, 0.1, -0.1]",
       "line 18: 'truth' must be a mapping (position:, orientation:)"},
      {"obstacles:", "obstacles: {position: [0, 0, 0]}", "line 14: 'obstacles' must be a list"},
      {"obstacles:",
       "obstacles: [{name: a, position: [0, 0, 0], size: [1, 1, 1]}, {name: a, position: [0, 0, "
       "0], size: [1, 1, 1]}]",
       "line 14: 'obstacles[1].name' 'a' is already used"},
      {"obstacles:", "obstacles: [{name: table, position: [0, 0, 0], size: [1, 1, 1]}]",
       "line 14: 'obstacles[0].name' 'table' is already used (names must differ from each other "
       "and 'table')"},
      {"obstacles:", "obstacles: [{position: [0, 0, 0], size: [1, 1, 1], colour: red}]",
       "line 14: unknown key 'obstacles[0].colour' (allowed: name, position, orientation, size)"},
      {"robot:", "robot: ../robots/nope.yaml",
       "line 7: 'robot' names '" + normal(kData + "/robots/nope.yaml") + "', which does not exist"},
      {"robot:", "robot: ../robots",
       "line 7: 'robot' names '" + normal(kData + "/robots") + "', which is not a regular file"},
      {"robot:", "robot: [a, b]", "line 7: 'robot' must be a string"},
      {"robot:", "robot:", "'robot' has no value"},  // no line: a null's mark is the next token's
      {"robot:", "robot: ~", "'robot' has no value"},
      {"robot:", "robot: ''", "line 7: 'robot' must not be empty"},
      {"arm:", "arm: right arm", "line 8: 'arm' is 'right arm': use letters, digits"},
      {"object:", "object: box:0.05,0.03", "line 15: object 'box:0.05,0.03': expected 3"},
      {"object:", "object: box:0.05,-0.03,0.08",
       "line 15: object 'box:0.05,-0.03,0.08': box side SY must be a positive length"},
      {"object:", "object: ../objects/none.yaml",
       "line 15: 'object' names '" + normal(kData + "/objects/none.yaml") +
           "', which does not exist"},
      {"object:", "object: mesh:../objects/none.obj,2",
       "line 15: 'object' names '" + normal(kData + "/objects/none.obj") +
           "', which does not exist"},
      {"object:", "object: mesh:../objects/horse.obj,-2",
       "line 15: 'object' 'mesh:" + normal(kData + "/objects/horse.obj") +
           ",-2': mesh SCALE must be a positive number"},
      {"object:", "object: 'mesh:'", "line 15: 'object' 'mesh:' needs a file path"},
      {"object:", "object: ../objects", "line 15: object '../objects': not a shape spec"},
      {"object:", "object: cube:1", "line 15: object 'cube:1': unknown shape kind 'cube'"},
      {"truth:", cam + "roi: [0, 0, 0, 10], head_joints: [0]}",
       "line 18: 'camera.roi[2]' (w) must be > 0"},
      {"truth:", cam + "roi: [0, 0, 10, 0], head_joints: [0]}",
       "line 18: 'camera.roi[3]' (h) must be > 0"},
      {"truth:", cam + "roi: [-1, 0, 10, 10], head_joints: [0]}",
       "line 18: 'camera.roi[0]' must be in 0..2147483647"},
      {"truth:", cam + "roi: [0, 1.5, 10, 10], head_joints: [0]}",
       "line 18: 'camera.roi[1]' must be a whole number of pixels (got '1.5')"},
      {"truth:", cam + "roi: [0, 0, 10], head_joints: [0]}",
       "line 18: 'camera.roi' must be [x, y, w, h]"},
      {"truth:", cam + "roi: [2147483000, 0, 1000, 10], head_joints: [0]}",
       "line 18: 'camera.roi' is too large"},
      {"truth:", cam + "roi: [0, 0, 10, 10], head_joints: [0], left_pose: {position: [0, 0, 0]}}",
       "line 18: 'camera' gives both 'left_pose' and 'head_joints': give one of them"},
      {"truth:", cam + "roi: [0, 0, 10, 10]}",
       "line 18: 'camera' needs 'left_pose' or 'head_joints'"},
      {"truth:", cam + "roi: [0, 0, 10, 10], head_joints: []}",
       "line 18: 'camera.head_joints' must not be empty"},
      {"truth:", "camera: {images: {left: l.png, right: r.png}, roi: [0, 0, 1, 1]}",
       "line 18: 'camera.calibration' is missing"},
      {"truth:", "camera: {calibration: c.yaml, images: {left: l.png}, roi: [0, 0, 1, 1]}",
       "line 18: 'camera.images.right' is missing"},
      {"truth:", "camera: {calibration: c.yaml, images: l.png, roi: [0, 0, 1, 1]}",
       "line 18: 'camera.images' must be a mapping (left:, right:)"},
      {"truth:", "camera: 7", "line 18: 'camera' must be a mapping"},
      {"truth:", "truth: {position: [0, 0, 0], orientation: [1, 0, 0, 0], colour: red}",
       "line 18: unknown key 'truth.colour' (allowed: position, orientation)"},
      {"truth:", "truth: {position: [0, 0, 0]",
       "line 19, column 1: YAML syntax error: end of map flow not found"},
      {"table:", "table: {position: [-0.45, 0, -0.165], size: [0.6, 1.2, 0.03]}}",
       "line 13, column 62: YAML syntax error: illegal flow end"},
      {"obstacles:", "obstacles: *nothing", "line 14"},
      {"obstacles:", "[a, b]: 1", "line 14: a key must be a plain name"},
  };
  for (const BadCase& c : cases) {
    const std::string text = edited(good, c);
    const std::string msg = input_error_of([&] { io::parse_scene(text, kFake); });
    EXPECT_THAT(msg, StartsWith(kFake + ": " + c.message))
        << "edit: '" << c.replacement << "' for '" << c.line_start << "'";
  }
}

TEST(SceneFile, WholeFileProblems) {
  EXPECT_EQ(input_error_of([] { io::parse_scene("", kFake); }),
            kFake +
                ": the file must be a YAML mapping (format: ugrasp.scene/1, robot:, arm:, "
                "table:, ...)");
  EXPECT_THAT(input_error_of([] { io::parse_scene("- a\n- b\n", kFake); }),
              StartsWith(kFake + ": line 1: the file must be a YAML mapping"));
  EXPECT_EQ(input_error_of([] { io::load_scene_file(kData + "/scenes/none.yaml"); }),
            kData + "/scenes/none.yaml: no such file");
  EXPECT_EQ(input_error_of([] { io::load_scene_file(kData + "/scenes"); }),
            kData + "/scenes: not a regular file");
  // A robot file given as a scene says what it is.
  EXPECT_THAT(input_error_of([] { io::load_scene_file(kData + "/robots/icub.yaml"); }),
              HasSubstr("'format' is 'ugrasp.robot/1', expected 'ugrasp.scene/1'"));
}

TEST(SceneFile, QuaternionsNormalisedOnceAndIdentityByDefault) {
  const std::string base = read_all(kBundled);
  const auto with_truth = [&](const std::string& truth) {
    return io::parse_scene(edited(base, {"truth:", truth, ""}), kFake).truth.value();
  };
  EXPECT_EQ(with_truth("truth: {position: [1, 2, 3]}").rotation.coeffs(),
            Quat::Identity().coeffs());
  const Quat q = with_truth("truth: {position: [1, 2, 3], orientation: [0, 0, 3, 4]}").rotation;
  EXPECT_EQ(q.coeffs(), Quat(0, 0, 0.6, 0.8).coeffs());
  // Unit input is kept bit for bit (no renormalisation drift through write/read cycles).
  const Quat u =
      with_truth("truth: {position: [0, 0, 0], orientation: [0.1, 0.7, -0.7, 0.1]}").rotation;
  EXPECT_EQ(u.w(), 0.1);
  EXPECT_EQ(u.x(), 0.7);
  EXPECT_EQ(u.y(), -0.7);
}

// Random corruptions of valid scenes (byte changes, truncations, duplicated and deleted spans)
// give a scene or an InputError naming the file: never a crash or another exception.
TEST(SceneFile, CorruptedScenesOnlyEverThrowInputError) {
  const std::vector<std::string> seeds = {
      read_all(kBundled), full_scene_text(false), full_scene_text(true),
      // block style too
      "format: ugrasp.scene/1\nrobot: ../robots/icub.yaml\narm: right\ntable:\n  position: "
      "[-0.45, 0.0, -0.165]\n  size: [0.6, 1.2, 0.03]\nobstacles:\n  - name: wall\n    position: "
      "[0, 1, 0]\n    size: [2, 0.1, 1]\nobject: sphere:0.02\n"};
  for (const std::string& s : seeds) ASSERT_NO_THROW(io::parse_scene(s, kFake)) << s;
  Rng rng(77);
  int parsed = 0, rejected = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    std::string s = seeds[rng.below(seeds.size())];
    const int edits = 1 + static_cast<int>(rng.below(3));
    for (int e = 0; e < edits && !s.empty(); ++e) {
      const std::size_t at = rng.below(s.size());
      switch (rng.below(6)) {
        case 0:
          s[at] = static_cast<char>(rng.below(256));
          break;
        case 1:
          s[at] = "0123456789 -.e\n:,[]{}#&*!|>'\"%@`"[rng.below(33)];
          break;
        case 2:
          s.resize(at);
          break;
        case 3:
          s.insert(at, s.substr(rng.below(s.size()), rng.below(24)));
          break;
        case 4:
          s.erase(at, rng.below(8));
          break;
        default:
          s[at] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[at])));
      }
    }
    try {
      const io::Scene r = io::parse_scene(s, kFake);
      EXPECT_TRUE(std::filesystem::is_regular_file(r.robot)) << s;
      EXPECT_FALSE(r.arm.empty());
      for (const io::SceneBox* b : {&r.table}) {
        EXPECT_TRUE(b->size.allFinite() && b->size.minCoeff() > 0.0) << s;
        EXPECT_NEAR(b->pose.rotation.norm(), 1.0, 1e-12) << s;
      }
      for (const io::SceneBox& b : r.obstacles)
        EXPECT_TRUE(b.size.allFinite() && b.size.minCoeff() > 0.0) << s;
      for (double q : r.start_joints) EXPECT_TRUE(std::isfinite(q)) << s;
      // Whatever parsed is written back to the same scene.
      EXPECT_EQ(scene_difference(r, io::parse_scene(io::scene_yaml(r), r.path)), "") << s;
      ++parsed;
    } catch (const InputError& e) {
      EXPECT_THAT(std::string(e.what()), StartsWith(kFake + ": ")) << s;
      ++rejected;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not an InputError: " << e.what() << "\nfor:\n" << s;
    }
  }
  // Both outcomes occur (a test that cannot fail would show only one).
  EXPECT_GT(parsed, 200);
  EXPECT_GT(rejected, 1500);
  std::cout << "corrupted scenes: " << parsed << " parsed, " << rejected << " rejected\n";
}

}  // namespace
}  // namespace ugrasp
