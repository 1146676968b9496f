// `ugrasp cloud` through the binary on a rendered scene of data/scenes: the cloud file records
// the viewpoint the JSON reports, --debug writes the stage images; every bad input exits 2 naming
// the file and the field with nothing written, and a pair without features exits 3 with the
// counts.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_run.hpp"
#include "ugrasp/io/point_cloud.hpp"
#include "ugrasp/io/scene_file.hpp"
#include "ugrasp/vision/image.hpp"

namespace ugrasp::vision {
namespace {

namespace fs = std::filesystem;
using ugrasp::test::run_cli;

// A rendered scene on which the chain finds points (docs/vision.md, measured table).
const fs::path kScene = fs::path(UGRASP_DATA_DIR) / "scenes" / "box_placement_5" / "scene.yaml";

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class CliCloud : public testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kScene)) GTEST_SKIP() << "no rendered scene " << kScene;
    dir_ = fs::path(testing::TempDir()) / ("ugrasp_cloud_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    scene_ = io::load_scene_file(kScene.string());
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  // The scene with its camera block changed, written into the temp dir.
  std::string write_scene(const io::SceneCamera& cam, const std::string& name = "scene.yaml") {
    io::Scene s = scene_;
    s.path = (dir_ / name).string();
    s.camera = cam;
    std::ofstream(s.path) << io::scene_yaml(s);
    return s.path;
  }
  std::string blank_png(const std::string& name, int w, int h) {
    GrayImage g;
    g.width = w;
    g.height = h;
    g.pixels.assign(static_cast<std::size_t>(w * h), 128);
    const std::string p = (dir_ / name).string();
    write_gray_png(p, g.view());
    return p;
  }
  // Runs `cloud` on `scene` with -o and --debug in the temp dir; checks nothing was written.
  ugrasp::test::CliRun run_failing(const std::string& scene, int code) {
    const auto r = run_cli("cloud --scene '" + scene + "' -o '" + (dir_ / "out.ply").string() +
                           "' --debug '" + (dir_ / "dbg").string() + "'");
    EXPECT_EQ(r.code, code) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out.ply"));
    if (code == 2) {
      EXPECT_FALSE(fs::exists(dir_ / "dbg"));
    }
    return r;
  }
  fs::path dir_;
  io::Scene scene_;
};

TEST_F(CliCloud, WritesTheCloudWithTheViewpointAndTheDebugImages) {
  const std::string out = (dir_ / "cloud.ply").string(), dbg = (dir_ / "debug").string();
  const auto r =
      run_cli("cloud --scene '" + kScene.string() + "' -o '" + out + "' --debug '" + dbg + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "ugrasp.cloud/1");
  const std::size_t points = j["counts"]["points"];
  EXPECT_GE(points, 8u);
  EXPECT_LE(points, j["counts"]["matches"].get<std::size_t>());
  EXPECT_GT(j["counts"]["features_left"].get<int>(), 0);
  EXPECT_GT(j["timings"]["total"].get<double>(), 0.0);
  const PointCloud cloud = io::read_point_cloud(out);
  EXPECT_EQ(cloud.size(), points);
  ASSERT_TRUE(cloud.viewpoint);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(cloud.viewpoint->translation[k], j["viewpoint"][k].get<double>(), 1e-9);
  for (const char* f : {"left_mask.png", "right_mask.png", "left_features.png", "matches.png",
                        "left_undistorted.png"})
    EXPECT_TRUE(fs::exists(fs::path(dbg) / f)) << f;
  // Without segmentation: no mask images, no segmentation block.
  const auto w = run_cli("cloud --scene '" + kScene.string() + "' --no-segmentation");
  ASSERT_EQ(w.code, 0) << w.err;
  const auto jw = nlohmann::json::parse(w.out);
  EXPECT_FALSE(jw["segmentation"].get<bool>());
  EXPECT_FALSE(jw.contains("left_segmentation"));
  EXPECT_EQ(jw["timings"]["segmentation"].get<double>(), 0.0);
}

TEST_F(CliCloud, MissingImageExits2NamingIt) {
  io::SceneCamera cam = *scene_.camera;
  cam.left_image = (dir_ / "nope.png").string();
  const auto r = run_failing(write_scene(cam), 2);
  EXPECT_NE(r.err.find("nope.png"), std::string::npos) << r.err;
}

TEST_F(CliCloud, ImagesOfDifferentSizesExit2NamingTheRightImage) {
  io::SceneCamera cam = *scene_.camera;
  cam.right_image = blank_png("small.png", 320, 240);
  const auto r = run_failing(write_scene(cam), 2);
  EXPECT_NE(r.err.find("small.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("320x240"), std::string::npos) << r.err;
}

TEST_F(CliCloud, ImagesNotOfTheCalibrationsSizeExit2NamingTheCalibration) {
  io::SceneCamera cam = *scene_.camera;
  cam.left_image = blank_png("l.png", 320, 240);
  cam.right_image = blank_png("r.png", 320, 240);
  cam.roi = {10, 10, 100, 100};
  const auto r = run_failing(write_scene(cam), 2);
  EXPECT_NE(r.err.find("image_width"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(cam.calibration), std::string::npos) << r.err;
}

TEST_F(CliCloud, CalibrationWithoutAKeyExit2NamingFileAndKey) {
  std::string text = read_text(scene_.camera->calibration);
  const std::size_t at = text.find("\nT:");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 3, "\nU:");
  const fs::path calib = dir_ / "calib.yaml";
  std::ofstream(calib) << text;
  io::SceneCamera cam = *scene_.camera;
  cam.calibration = calib.string();
  const auto r = run_failing(write_scene(cam), 2);
  EXPECT_NE(r.err.find("calib.yaml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("key T"), std::string::npos) << r.err;
}

TEST_F(CliCloud, RoiOutsideTheImageExits2NamingTheField) {
  io::SceneCamera cam = *scene_.camera;
  cam.roi = {600, 16, 100, 100};
  const auto r = run_failing(write_scene(cam), 2);
  EXPECT_NE(r.err.find("camera.roi"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("scene.yaml"), std::string::npos) << r.err;
}

TEST_F(CliCloud, NoFeaturesExit3WithTheCounts) {
  io::SceneCamera cam = *scene_.camera;
  cam.left_image = blank_png("l.png", 640, 480);
  cam.right_image = blank_png("r.png", 640, 480);
  const auto r = run_failing(write_scene(cam), 3);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["counts"]["features_left"].get<int>(), 0);
  EXPECT_EQ(j["counts"]["points"].get<int>(), 0);
  EXPECT_TRUE(j["output"].is_null());
  EXPECT_NE(r.err.find("no features"), std::string::npos) << r.err;
}

TEST_F(CliCloud, BadOptionsExit2) {
  EXPECT_EQ(run_cli("cloud --scene '" + kScene.string() + "' --features surf").code, 2);
  const auto r =
      run_cli("cloud --scene '" + kScene.string() + "' -o '" + (dir_ / "cloud.txt").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(dir_ / "cloud.txt"));
}

}  // namespace
}  // namespace ugrasp::vision
