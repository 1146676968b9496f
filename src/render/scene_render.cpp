// `ugrasp render` as a library call (include/ugrasp/render/scene_render.hpp).
#include "ugrasp/render/scene_render.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>
#include <vector>

#include "ugrasp/core/error.hpp"
#include "ugrasp/io/object_file.hpp"
#include "ugrasp/io/output_file.hpp"
#include "ugrasp/io/shape_spec.hpp"
#include "ugrasp/robot/model.hpp"
#include "ugrasp/vision/calibration.hpp"

namespace ugrasp::render {
namespace fs = std::filesystem;

std::string encode_png(const RgbImage& image) {
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<std::uint8_t> buf;
  if (!cv::imencode(".png", bgr, buf)) throw std::runtime_error("PNG encoding failed");
  return std::string(buf.begin(), buf.end());
}

RenderFilesResult render_scene_files(const std::string& scene_file, const std::string& out_dir,
                                     const RenderOptions& options) {
  const io::Scene in = io::load_scene_file(scene_file);
  if (!in.truth)
    throw InputError(scene_file, "'truth' is missing: the renderer puts the object there");
  if (in.object.empty())
    throw InputError(scene_file, "'object' is missing: the renderer needs the object to draw");
  if (!in.camera)
    throw InputError(scene_file,
                     "'camera' is missing: give camera.head_joints (or camera.left_pose)");
  const robot::RobotModel robot = robot::load_robot_model(in.robot);
  const StereoRig rig =
      in.camera->left_pose
          ? rig_from_left_pose(robot, *in.camera->left_pose)
          : rig_from_head_joints(robot, in.camera->head_joints, scene_file, "camera.head_joints");
  if (rig.left.intrinsics.width != rig.right.intrinsics.width ||
      rig.left.intrinsics.height != rig.right.intrinsics.height)
    throw InputError(robot.file, "cameras.left and cameras.right must have the same image size");

  AnyShape shape = Sphere(1.0);
  io::TextureHints texture = default_texture();
  if (io::is_object_file_spec(in.object)) {
    io::ObjectModel m = io::load_object_file(in.object);
    shape = std::move(m.shape);
    texture = std::move(m.texture);
  } else {
    shape = io::load_shape(in.object, scene_file + ": object");
  }
  const RenderScene scene(in, shape, texture, *in.truth);
  const fs::path dir(out_dir);
  io::Scene out = in;
  out.path = (dir / "scene.yaml").string();
  out.camera->calibration = (dir / "calib.yaml").string();
  out.camera->left_image = (dir / "left.png").string();
  out.camera->right_image = (dir / "right.png").string();
  const vision::StereoCalibration calib = calibration_of(rig);

  const auto t0 = std::chrono::steady_clock::now();
  const RenderedView left = render_view(scene, rig.left, options, 0);
  const RenderedView right = render_view(scene, rig.right, options, 1);
  const auto t1 = std::chrono::steady_clock::now();

  // The rectangle holds the object's silhouette (centre-ray labels) with a margin.
  const std::array<int, 4> roi = scene_table_roi(in.table, rig.left, left, scene_file + ": table");
  out.camera->roi = roi;

  RenderFilesResult r;
  r.directory = out_dir;
  r.roi = roi;
  r.baseline = calib.baseline();
  r.render_seconds = std::chrono::duration<double>(t1 - t0).count();
  for (std::uint8_t l : left.labels) r.object_pixels_left += l == kObject;
  for (std::uint8_t l : right.labels) r.object_pixels_right += l == kObject;

  const std::vector<std::pair<std::string, std::string>> files = {
      {out.camera->left_image, encode_png(left.image)},
      {out.camera->right_image, encode_png(right.image)},
      {out.camera->calibration,
       vision::format_stereo_calibration(calib, vision::CalibrationFormat::kYaml)},
      {out.path, io::scene_yaml(out)}};

  std::error_code ec;
  const bool created = !fs::exists(dir, ec);
  if (created && !fs::create_directories(dir, ec))
    throw InputError(out_dir, "cannot create the directory: " + ec.message());
  if (!fs::is_directory(dir, ec)) throw InputError(out_dir, "is not a directory");
  std::vector<std::string> written;
  try {
    for (const auto& [path, contents] : files) {
      io::write_file_atomically(path, contents);
      written.push_back(path);
    }
  } catch (...) {
    for (const std::string& p : written) fs::remove(p, ec);
    if (created) fs::remove(dir, ec);
    throw;
  }
  return r;
}

}  // namespace ugrasp::render
