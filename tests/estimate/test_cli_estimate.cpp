// `ugrasp estimate` through the built binary (UGRASP_CLI): particles.json contents, the PLY
// frames, thread-count independence, and bad input (exit 2, a message naming the option or
// file, no output file).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "estimate_test_util.hpp"
#include "ugrasp/io/point_cloud.hpp"
#include "ugrasp/shape/box.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp::estimate {
namespace {

namespace fs = std::filesystem;
using testing::kEye;

class EstimateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ugrasp_estimate_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // A box cloud with the viewpoint recorded in the file, and one without (.xyz).
    const Box box(0.055, 0.035, 0.085);
    Rng rng(5);
    truth_ = testing::random_pose_in_front(rng);
    synth::SynthOptions o;
    o.points = 20;
    o.outlier_fraction = 0.1;
    o.seed = 8;
    const auto cloud = synth::make_synthetic_cloud(box, truth_, kEye, o);
    PointCloud pc;
    pc.points = cloud.points;
    pc.viewpoint = Pose(Quat::Identity(), kEye);
    io::write_point_cloud(path("cloud.ply"), pc);
    pc.viewpoint.reset();
    io::write_point_cloud(path("cloud.xyz"), pc);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // Runs `ugrasp estimate ARGS`; returns the exit code, stderr in err_.
  int run(const std::string& args) {
    const std::string err = path("stderr.txt");
    const std::string cmd =
        std::string(UGRASP_CLI) + " estimate " + args + " > " + path("stdout.txt") + " 2> " + err;
    const int status = std::system(cmd.c_str());
    std::ifstream in(err);
    std::stringstream ss;
    ss << in.rdbuf();
    err_ = ss.str();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  static std::string viewpoint_arg() {
    std::ostringstream s;
    s.precision(17);
    s << " --viewpoint " << kEye.x() << "," << kEye.y() << "," << kEye.z();
    return s.str();
  }

  std::string box_args() const {
    return "--shape box:0.055,0.035,0.085 --cloud " + path("cloud.ply");
  }

  fs::path dir_;
  Pose truth_;
  std::string err_;
};

TEST_F(EstimateCli, WritesParticlesJsonAndPly) {
  ASSERT_EQ(run(box_args() + viewpoint_arg() + " --seed 3 -o " + path("p.json") + " --ply " +
                path("frames.ply")),
            0)
      << err_;
  std::ifstream in(path("p.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("format"), "ugrasp.particles/1");
  EXPECT_EQ(j.at("parameters").at("iterations"), 35);
  EXPECT_EQ(j.at("parameters").at("per_neighborhood"), 15);
  EXPECT_DOUBLE_EQ(j.at("parameters").at("sigma").get<double>(), 0.005);
  EXPECT_DOUBLE_EQ(j.at("parameters").at("keep_fraction").get<double>(), 0.8);
  EXPECT_EQ(j.at("parameters").at("seed"), 3);
  EXPECT_EQ(j.at("input").at("points"), 20);
  EXPECT_EQ(j.at("input").at("kept_points"), 16);
  const auto& particles = j.at("particles");
  ASSERT_GT(particles.size(), 100u);
  double sum = 0.0, previous = 1.0;
  for (const auto& p : particles) {
    ASSERT_EQ(p.at("position").size(), 3u);
    ASSERT_EQ(p.at("orientation").size(), 4u);
    const double w = p.at("weight").get<double>();
    ASSERT_GE(w, 0.0);
    ASSERT_LE(w, previous);  // sorted by weight
    previous = w;
    sum += w;
    double n2 = 0.0;
    for (const auto& c : p.at("orientation")) n2 += c.get<double>() * c.get<double>();
    ASSERT_NEAR(n2, 1.0, 1e-12);
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_EQ(j.at("best").at("position"), particles[0].at("position"));
  const auto& cov = j.at("mean").at("covariance");
  ASSERT_EQ(cov.size(), 6u);
  for (int r = 0; r < 6; ++r) {
    ASSERT_EQ(cov[r].size(), 6u);
    EXPECT_GT(cov[r][r].get<double>(), 0.0);
    for (int c = 0; c < 6; ++c) EXPECT_DOUBLE_EQ(cov[r][c].get<double>(), cov[c][r].get<double>());
  }
  EXPECT_EQ(j.at("mean").at("covariance_order"), nlohmann::json({"x", "y", "z", "rx", "ry", "rz"}));
  EXPECT_GE(j.at("clusters").size(), 1u);
  EXPECT_EQ(j.at("spread").at("position").at("std").size(), 3u);
  EXPECT_EQ(j.at("spread").at("orientation").at("axes").size(), 3u);
  EXPECT_TRUE(j.at("ready_to_grasp").is_boolean());
  EXPECT_FALSE(j.at("readiness").at("reason").get<std::string>().empty());
  EXPECT_GT(j.at("timing").at("estimate_seconds").get<double>(), 0.0);
  EXPECT_EQ(j.at("timing").at("iterations").size(), 36u);
  EXPECT_TRUE(j.at("cap_hit").is_boolean());
  // The estimate is near the truth.
  const auto& bp = j.at("best").at("position");
  EXPECT_LT((Vec3(bp[0], bp[1], bp[2]) - truth_.translation).norm(), 0.02);

  // PLY: 3 thin triangles (9 vertices) per particle, binary little-endian.
  std::ifstream ply(path("frames.ply"), std::ios::binary);
  std::string line;
  std::getline(ply, line);
  EXPECT_EQ(line, "ply");
  std::getline(ply, line);
  EXPECT_EQ(line, "format binary_little_endian 1.0");
  bool vertex_line = false, face_line = false;
  while (std::getline(ply, line) && line != "end_header") {
    if (line == "element vertex " + std::to_string(9 * particles.size())) vertex_line = true;
    if (line == "element face " + std::to_string(3 * particles.size())) face_line = true;
  }
  EXPECT_TRUE(vertex_line);
  EXPECT_TRUE(face_line);
  const auto header_end = ply.tellg();
  ply.seekg(0, std::ios::end);
  EXPECT_EQ(static_cast<std::size_t>(ply.tellg() - header_end),
            particles.size() * (9 * (12 + 3) + 3 * (1 + 12)));
}

// Same seed: the same particles.json with 1, 2 and 8 threads, byte for byte once the timing
// and the thread count are left out; the viewpoint read from the cloud file. Both outlier
// models.
TEST_F(EstimateCli, ThreadCountDoesNotChangeTheResult) {
  for (const std::string model : {"trimmed", "mixture"}) {
    const std::string common = box_args() + " --iterations 12 --seed 9 --outlier-model " + model;
    std::vector<std::string> texts;
    for (const std::string threads : {"1", "2", "8"}) {
      const std::string out = path("threads_" + threads + ".json");
      ASSERT_EQ(run(common + " --threads " + threads + " -o " + out), 0) << err_;
      std::ifstream in(out);
      auto j = nlohmann::ordered_json::parse(in);
      EXPECT_EQ(j.at("parameters").at("viewpoint_source"), "cloud file");
      EXPECT_EQ(j.at("parameters").at("outlier_model"), model);
      EXPECT_GT(j.at("particles").size(), 100u);
      j.erase("timing");
      j.at("parameters").erase("threads");
      texts.push_back(j.dump(1));
    }
    EXPECT_EQ(texts[0], texts[1]) << model;
    EXPECT_EQ(texts[0], texts[2]) << model;
  }
}

TEST_F(EstimateCli, PrintsToStdoutWithoutOutputFile) {
  ASSERT_EQ(run(box_args() + " --iterations 6"), 0) << err_;
  std::ifstream out(path("stdout.txt"));
  EXPECT_EQ(nlohmann::json::parse(out).at("format"), "ugrasp.particles/1");
  // No progress bar: stderr is not a terminal. (Six iterations leave the box unresolved, so
  // the fit warning is expected there, and correct.)
  EXPECT_EQ(err_.find("ugrasp estimate ["), std::string::npos) << err_;
  EXPECT_NE(err_.find("warning: the cloud does not fit"), std::string::npos) << err_;
}

// Every bad input: exit 2, a message naming what is wrong, and no output file.
TEST_F(EstimateCli, BadInputExitsTwoWithoutOutput) {
  {
    std::ofstream f(path("two.xyz"));
    f << "0 0 0\n0.01 0 0\n";
  }
  {
    std::ofstream f(path("nan.xyz"));
    f << "-0.3 0 0\n-0.31 0 0\nnan 0 0\n-0.3 0.01 0\n";
  }
  const std::string out = " -o " + path("out.json") + " --ply " + path("out.ply");
  const std::string box = "--shape box:0.055,0.035,0.085";
  const std::string vp = viewpoint_arg();
  const struct {
    std::string args, mentions;
  } cases[] = {
      {box + " --cloud " + path("two.xyz") + vp, "at least 3"},
      {box + " --cloud " + path("nan.xyz") + vp, "nan.xyz"},
      {box + " --cloud " + path("missing.ply") + vp, "missing.ply"},
      {box + " --cloud " + path("cloud.xyz"), "--viewpoint"},  // the .xyz records none
      {box_args() + " --viewpoint nan,0,0", "--viewpoint"},
      {box_args() + " --viewpoint 1,2", "--viewpoint"},
      {box_args() + vp + " --sigma 0", "--sigma"},
      {box_args() + vp + " --sigma -0.001", "--sigma"},
      {box_args() + vp + " --sigma inf", "--sigma"},
      {box_args() + vp + " --iterations 0", "--iterations"},
      {box_args() + vp + " --iterations -3", "--iterations"},
      {box_args() + vp + " --per-neighborhood 0", "--per-neighborhood"},
      {box_args() + vp + " --keep-fraction 0", "--keep-fraction"},
      {box_args() + vp + " --keep-fraction 1.5", "--keep-fraction"},
      {box_args() + vp + " --outlier-model huber", "--outlier-model"},
      {box_args() + vp + " --outlier-model mixture --outlier-fraction 0", "--outlier-fraction"},
      {box_args() + vp + " --outlier-model mixture --outlier-fraction 1", "--outlier-fraction"},
      {box_args() + vp + " --outlier-fraction x", "--outlier-fraction"},
      {box_args() + vp + " --outlier-model mixture --outlier-radius 0", "--outlier-radius"},
      {box_args() + vp + " --outlier-radius -1", "--outlier-radius"},
      {box_args() + vp + " --threads x", "--threads"},
      {box_args() + vp + " --threads 5000", "--threads"},
      {box_args() + vp + " --max-particles 0", "--max-particles"},
      {box_args() + vp + " --hold-zoom-ess 1.5", "--hold-zoom-ess"},
      {box_args() + vp + " --hold-zoom-ess -0.1", "--hold-zoom-ess"},
      {box_args() + vp + " --max-points 2", "--max-points"},
      {box_args() + vp + " --min-ess -1", "--min-ess"},
      {box_args() + vp + " --scene " + path("no_scene.yaml"), "no_scene.yaml"},
      {"--shape mesh:" + path("none.stl") + " --cloud " + path("cloud.ply") + vp, "none.stl"},
      {"--shape box:0,0.03,0.08 --cloud " + path("cloud.ply") + vp, "--shape"},
      {"--shape teapot --cloud " + path("cloud.ply") + vp, "--shape"},
  };
  for (const auto& c : cases) {
    EXPECT_EQ(run(c.args + out), 2) << c.args << "\n" << err_;
    EXPECT_NE(err_.find(c.mentions), std::string::npos) << c.args << "\n" << err_;
    EXPECT_FALSE(fs::exists(path("out.json"))) << c.args;
    EXPECT_FALSE(fs::exists(path("out.ply"))) << c.args;
  }
}

// A cloud written in millimetres runs (exit 0) but warns on stderr, and particles.json says the
// fit failed and the pose is not ready to grasp; the metre cloud passes silently.
TEST_F(EstimateCli, FitFailureWarnsAndIsNeverReady) {
  PointCloud pc = io::read_point_cloud(path("cloud.ply"));
  for (Vec3& p : pc.points) p *= 1000.0;
  pc.viewpoint = Pose(Quat::Identity(), 1000.0 * kEye);
  io::write_point_cloud(path("cloud_mm.ply"), pc);
  ASSERT_EQ(run("--shape box:0.055,0.035,0.085 --cloud " + path("cloud_mm.ply") + " -o " +
                path("mm.json")),
            0)
      << err_;
  EXPECT_NE(err_.find("warning: the cloud does not fit the model"), std::string::npos) << err_;
  std::ifstream in(path("mm.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_FALSE(j.at("fit").at("consistent").get<bool>());
  EXPECT_FALSE(j.at("ready_to_grasp").get<bool>());
  EXPECT_GT(j.at("fit").at("statistic").get<double>(), j.at("fit").at("threshold").get<double>());

  ASSERT_EQ(run(box_args() + viewpoint_arg() + " -o " + path("m.json")), 0) << err_;
  EXPECT_EQ(err_.find("warning"), std::string::npos) << err_;
  std::ifstream in2(path("m.json"));
  EXPECT_TRUE(nlohmann::json::parse(in2).at("fit").at("consistent").get<bool>());
}

// --scene: the scene file's table is a prior; its points are dropped and reported.
TEST_F(EstimateCli, SceneTableIsAPrior) {
  const Box box(0.055, 0.035, 0.085);
  const auto sc = testing::table_scene(box, 18, 12, 301);
  PointCloud pc;
  pc.points = sc.points;
  pc.viewpoint = Pose(Quat::Identity(), kEye);
  io::write_point_cloud(path("table.ply"), pc);
  std::ofstream(path("scene.yaml"))
      << "format: ugrasp.scene/1\nrobot: " << UGRASP_DATA_DIR << "/robots/icub.yaml\n"
      << "arm: right\ntable: {position: [-0.35, 0.0, -0.025], orientation: [1, 0, 0, 0], "
         "size: [1.0, 1.0, 0.05]}\n";
  ASSERT_EQ(run("--shape box:0.055,0.035,0.085 --cloud " + path("table.ply") + " --scene " +
                path("scene.yaml") + " -o " + path("s.json")),
            0)
      << err_;
  std::ifstream in(path("s.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("input").at("input_points"), 30);
  EXPECT_GE(j.at("input").at("scene_points_removed").get<int>(), 11);
  EXPECT_EQ(
      j.at("input").at("points").get<int>() + j.at("input").at("scene_points_removed").get<int>(),
      30);
  EXPECT_EQ(j.at("parameters").at("scene").at("boxes").size(), 1u);
}

}  // namespace
}  // namespace ugrasp::estimate
