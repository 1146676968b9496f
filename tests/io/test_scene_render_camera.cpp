// Scene files whose camera block only says where the cameras are (a scene to render): camera
// without calibration, images and roi (docs/scenes.md "Camera"; written by scene_yaml the same
// way), and the all-or-none rule for the recorded pair's keys.
#include <gtest/gtest.h>

#include <string>

#include "ugrasp/core/error.hpp"
#include "ugrasp/io/scene_file.hpp"

namespace ugrasp::io {
namespace {

const std::string kPath = std::string(UGRASP_DATA_DIR) + "/scenes/test_render_camera.yaml";
const std::string kHead =
    "format: ugrasp.scene/1\nrobot: ../robots/icub.yaml\narm: right\n"
    "table: {position: [-0.45, 0.0, -0.165], size: [0.6, 1.2, 0.03]}\n";

TEST(SceneRenderCamera, PoseOnlyCameraReadsAndRoundTrips) {
  const Scene s =
      parse_scene(kHead + "camera: {head_joints: [0, 0, 0, -0.4, 0, 0, -0.3, 0, 0.1]}\n", kPath);
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_FALSE(s.camera->recorded());
  EXPECT_EQ(s.camera->head_joints.size(), 9u);
  EXPECT_EQ(s.camera->head_joints[6], -0.3);
  EXPECT_TRUE(s.camera->calibration.empty());
  EXPECT_EQ(s.camera->roi, (std::array<int, 4>{0, 0, 0, 0}));
  const std::string text = scene_yaml(s);
  EXPECT_EQ(text.find("calibration"), std::string::npos) << text;
  EXPECT_EQ(text.find("roi"), std::string::npos) << text;
  const Scene back = parse_scene(text, kPath);
  ASSERT_TRUE(back.camera.has_value());
  EXPECT_EQ(back.camera->head_joints, s.camera->head_joints);
  EXPECT_FALSE(back.camera->recorded());

  const Scene p =
      parse_scene(kHead + "camera: {left_pose: {position: [-0.05, 0.034, 0.35]}}\n", kPath);
  ASSERT_TRUE(p.camera->left_pose.has_value());
  EXPECT_FALSE(p.camera->recorded());
}

TEST(SceneRenderCamera, RecordedPairStillNeedsAllThreeKeys) {
  const Scene r = parse_scene(kHead +
                                  "camera: {calibration: c.yaml, images: {left: l.png, right: "
                                  "r.png}, roi: [1, 2, 3, 4], head_joints: [0]}\n",
                              kPath);
  EXPECT_TRUE(r.camera->recorded());
  const struct {
    std::string camera, message;
  } cases[] = {
      {"{calibration: c.yaml, head_joints: [0]}", "'camera.images' is missing"},
      {"{roi: [0, 0, 1, 1], head_joints: [0]}", "'camera.calibration' is missing"},
      {"{calibration: c.yaml, images: {left: l.png, right: r.png}, head_joints: [0]}",
       "'camera.roi' is missing"},
      {"{}", "'camera' needs 'left_pose' or 'head_joints'"},
  };
  for (const auto& c : cases) {
    try {
      parse_scene(kHead + "camera: " + c.camera + "\n", kPath);
      ADD_FAILURE() << "accepted " << c.camera;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace ugrasp::io
