// `ugrasp render` end to end: the shipped box-front scene regenerates bit for bit, the written
// scene reads back with its ROI and calibration, and bad input exits 2 leaving nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_run.hpp"
#include "ugrasp/io/scene_file.hpp"
#include "ugrasp/vision/calibration.hpp"

namespace ugrasp::test {
namespace {

namespace fs = std::filesystem;
const std::string kScenes = std::string(UGRASP_DATA_DIR) + "/scenes";

TEST(CliRender, RegeneratesTheShippedBoxFrontPairBitForBit) {
  const std::string out = test_dir("ugrasp_render_cli") + "/box_front";
  const CliRun r =
      run_cli("render --scene '" + kScenes + "/box_front/render.yaml' -o '" + out + "' --seed 1");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["baseline"].get<double>(), 0.068, 1e-12);
  EXPECT_GT(j["object_pixels"]["left"].get<double>(), 2000);
  for (const char* f : {"left.png", "right.png", "calib.yaml"})
    EXPECT_EQ(read_text(out + "/" + f), read_text(kScenes + "/box_front/" + f)) << f;
  const io::Scene s = io::load_scene_file(out + "/scene.yaml");
  ASSERT_TRUE(s.camera && s.camera->recorded());
  EXPECT_EQ(s.camera->left_image, out + "/left.png");
  EXPECT_EQ(s.camera->roi, io::load_scene_file(kScenes + "/box_front/scene.yaml").camera->roi);
  ASSERT_TRUE(s.truth.has_value());
  EXPECT_EQ(s.truth->translation, Vec3(-0.30, 0.10, -0.1075));
  const vision::StereoCalibration c = vision::read_stereo_calibration(s.camera->calibration);
  EXPECT_NEAR(c.baseline(), 0.068, 1e-12);

  // Another seed: other noise, so other bytes.
  const std::string out2 = test_dir("ugrasp_render_cli") + "/seed2";
  ASSERT_EQ(run_cli("render --scene '" + kScenes + "/box_front/render.yaml' -o '" + out2 +
                    "' --seed 2 --supersampling 1")
                .code,
            0);
  EXPECT_NE(read_text(out2 + "/left.png"), read_text(out + "/left.png"));
}

TEST(CliRender, BadInputExitsTwoAndWritesNothing) {
  const std::string out = test_dir("ugrasp_render_cli") + "/bad";
  // The committed scene has no camera block: nothing to render from.
  CliRun r = run_cli("render --scene '" + kScenes + "/box_front.yaml' -o '" + out + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("box_front.yaml: 'camera' is missing"), std::string::npos) << r.err;
  r = run_cli("render --scene '" + kScenes + "/box_front/render.yaml' -o '" + out + "' --seed -1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--seed"), std::string::npos) << r.err;
  r = run_cli("render --scene '" + kScenes + "/none.yaml' -o '" + out + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("none.yaml"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace ugrasp::test
