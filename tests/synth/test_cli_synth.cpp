// `ugrasp synth` through the built binary (UGRASP_CLI): outputs, determinism against the library,
// exit codes, and no output file after any failure.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli/cli_run.hpp"
#include "io/io_test_util.hpp"
#include "ugrasp/io/output_file.hpp"
#include "ugrasp/io/point_cloud.hpp"
#include "ugrasp/io/shape_spec.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

using test::CliRun;

CliRun run_cli(const test::ScratchDir& dir, const std::string& args) {
  return test::run_cli(args, dir.path().string());
}

const std::string kBox = UGRASP_DATA_DIR "/objects/box.yaml";
const std::string kCommon =
    " --pose -0.35,0.02,-0.1,0.98,0.05,-0.1,0.15 --viewpoint 0,0.1,0.3 --points 20";

TEST(CliSynth, WritesCloudAndTruthThatMatchTheLibrary) {
  test::ScratchDir dir("cli");
  const CliRun r = run_cli(dir, "synth --shape " + kBox + kCommon +
                                    " --outliers 0.1 --bias 0,0,1,3 --bias view,1 --seed 5 -o "
                                    "cloud.ply");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\"format\": \"ugrasp.synth/1\""));
  const PointCloud cloud = io::read_point_cloud(dir.file("cloud.ply"));
  ASSERT_EQ(cloud.size(), 20u);
  ASSERT_TRUE(cloud.viewpoint);
  EXPECT_EQ(cloud.viewpoint->translation, Vec3(0, 0.1, 0.3));
  ASSERT_TRUE(fs::exists(dir.file("cloud.truth.json")));
  const synth::SyntheticTruth t = synth::read_truth_file(dir.file("cloud.truth.json"));
  EXPECT_EQ(t.cloud_file, "cloud.ply");
  EXPECT_EQ(t.shape_spec, kBox);
  EXPECT_EQ(t.shape_model, "box:0.055,0.035,0.085");
  EXPECT_EQ(t.outlier_indices.size(), 2u);
  EXPECT_EQ(t.options.seed, 5u);
  EXPECT_EQ(t.options.bias.direction_strength, 3.0);
  EXPECT_EQ(t.options.bias.view_strength, 1.0);
  // The same cloud from the library with the same inputs, to float precision (binary float PLY).
  synth::SynthOptions o = t.options;
  const AnyShape shape = io::load_shape(kBox);
  const auto lib = std::visit(
      [&](const auto& s) { return synth::make_synthetic_cloud(s, t.pose, t.viewpoint, o); }, shape);
  for (std::size_t i = 0; i < 20; ++i)
    EXPECT_LT((lib.points[i] - cloud.points[i]).cwiseAbs().maxCoeff(), 1e-7) << i;
  EXPECT_EQ(lib.outlier_indices, t.outlier_indices);
}

TEST(CliSynth, EveryFormatByExtension) {
  test::ScratchDir dir("cli");
  for (const std::string name : {"a.pcd", "b.XYZ", "c.ply"}) {
    for (const std::string flags : {"", " --ascii --double"}) {
      const CliRun r = run_cli(
          dir, "synth --shape sphere:0.02" + kCommon + flags + " -o " + name + " --truth t.json");
      ASSERT_EQ(r.code, 0) << name << flags << ": " << r.err;
      EXPECT_EQ(io::read_point_cloud(dir.file(name)).size(), 20u) << name;
      EXPECT_EQ(synth::read_truth_file(dir.file("t.json")).options.points, 20u);
    }
  }
  // The horse mesh, with occlusion, via its object file.
  const CliRun h =
      run_cli(dir, "synth --shape " UGRASP_DATA_DIR "/objects/horse.yaml" + kCommon + " -o h.ply");
  ASSERT_EQ(h.code, 0) << h.err;
  EXPECT_EQ(io::read_point_cloud(dir.file("h.ply")).size(), 20u);
}

// A failing run exits 2, names the option, and leaves the directory as it was.
void expect_failure(const std::string& args, const std::string& message) {
  test::ScratchDir dir("cli");
  io::write_file_atomically(dir.file("old.ply"), "previous contents");
  const CliRun r = run_cli(dir, "synth " + args);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
  EXPECT_THAT(r.err, HasSubstr(message)) << args;
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    ++files;
    EXPECT_EQ(e.path().filename(), "old.ply") << "left behind by: " << args;
  }
  EXPECT_EQ(files, 1u);
  EXPECT_EQ(io::read_text_file(dir.file("old.ply")), "previous contents");
}

TEST(CliSynth, BadInputExitsTwoAndWritesNothing) {
  const std::string ok = " --shape sphere:0.02" + kCommon;
  expect_failure("--shape cone:1,2" + kCommon + " -o old.ply", "unknown shape kind 'cone'");
  expect_failure("--shape box:0.05,0,0.03" + kCommon + " -o old.ply",
                 "box side SY must be a positive length");
  expect_failure("--shape mesh:/no/such.stl" + kCommon + " -o old.ply",
                 "mesh file '/no/such.stl' does not exist");
  expect_failure("--shape /no/such/object.yaml" + kCommon + " -o old.ply", "no such file");
  {
    // A mesh with no triangles (three vertices, no faces) and NaN in the pose.
    test::ScratchDir mesh_dir("cli_mesh");
    const std::string points = mesh_dir.file("points.obj");
    test::write_bytes(points, "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    expect_failure("--shape mesh:" + points + kCommon + " -o old.ply", points);
  }
  expect_failure(
      "--shape sphere:0.02 --pose -0.35,nan,0,1,0,0,0 --viewpoint 0,0,0 --points 5 -o old.ply",
      "--pose: value 2 is not finite");
  expect_failure(ok + " --sigma -1 -o old.ply", "--sigma: must be >= 0");
  expect_failure(ok + " --sigma abc -o old.ply", "--sigma: value 1 ('abc') is not a number");
  expect_failure(ok + " --outliers 1.5 -o old.ply", "--outliers: must be a fraction in [0, 1]");
  expect_failure(
      "--shape sphere:0.02 --pose -0.35,0,0,1,0,0,0 --viewpoint 0,0,0 --points 0 "
      "-o old.ply",
      "--points: '0' is out of range (1..10000000)");
  expect_failure(
      "--shape sphere:0.02 --pose -0.35,0,0,1,0,0,0 --viewpoint 0,0,0 --points 10000001 "
      "-o old.ply",
      "--points: '10000001' is out of range");
  expect_failure(ok + " --bias 0,0,0,3 -o old.ply", "the direction X,Y,Z must not be zero");
  expect_failure(ok + " --bias view,-1 -o old.ply", "strength K must be >= 0");
  expect_failure(ok + " --seed -4 -o old.ply", "--seed: '-4' is not a whole number");
  expect_failure(ok + " --seed 1e3 -o old.ply", "--seed: '1e3' is not a whole number");
  expect_failure(ok + " --sigma 1e999 -o old.ply", "--sigma: value 1 ('1e999') is out of range");
  expect_failure(ok + " --outlier-margin 1e308 --outliers 0.5 -o old.ply",
                 "--outlier-margin: must be in [0, 100] (metres)");
  expect_failure(ok + " -o old.txt", "unknown point-cloud file extension '.txt'");
  expect_failure(ok + " -o missing_dir/c.ply",
                 "missing_dir/c.ply: cannot open for writing: directory 'missing_dir' does not "
                 "exist");
  // A bad --truth path must not leave a new cloud behind, nor a bad -o path a new truth file.
  expect_failure(ok + " -o new.ply --truth missing_dir/t.json",
                 "missing_dir/t.json: cannot open for writing: directory 'missing_dir'");
  expect_failure(ok + " -o missing_dir/c.ply --truth t.json", "directory 'missing_dir'");
  expect_failure(ok + " -o new.ply --truth .", ".: cannot write: it is a directory");
  expect_failure(ok + " -o old.ply --truth old.ply", "--truth: must differ from the cloud file");
  expect_failure(
      "--shape sphere:0.02 --pose -0.35,0,0,0,0,0,0 --viewpoint 0,0,0 --points 5 "
      "-o old.ply",
      "--pose: quaternion (qw, qx, qy, qz) is zero");
  expect_failure(
      "--shape sphere:0.02 --pose -0.35,0,0,1,0,0,0 --viewpoint -0.35,0,0 "
      "--points 5 -o old.ply",
      "no surface point faces the viewpoint");
  expect_failure("--shape sphere:0.02 --pose -0.35,0,0,1,0,0,0 --points 5 -o old.ply",
                 "--viewpoint is required");
}

}  // namespace
}  // namespace ugrasp
