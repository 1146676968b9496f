// particles.json's particle lines are written without building json objects: they must read
// back to exactly the doubles in memory, keep the type of integral values (1.0, not 1), write
// null for non-finite ones, and keep the key order of the rest of the file.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "ugrasp/estimate/particles_file.hpp"

using namespace ugrasp;
using namespace ugrasp::estimate;

namespace {

PoseEstimate three_particles() {
  PoseEstimate est;
  Particle a;
  a.pose = Pose(Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized())), Vec3(0.1, -0.2, 1e-7));
  a.weight = 1.0;  // integral: must stay a float in JSON
  a.log_likelihood = -0.0;
  Particle b;
  b.pose = Pose(Quat(0.5, 0.5, -0.5, 0.5), Vec3(-0.2578264800897986, 1.0 / 3.0, 123456.0));
  b.weight = 1.6511871811235702e-12;
  b.log_likelihood = -22.438248623096914;
  Particle c = b;
  c.log_likelihood = -std::numeric_limits<double>::infinity();
  est.series.particles = {a, b, c};
  est.series.best = a;
  est.analysis.cluster_of = {0, 1};  // the third particle has no cluster: -1
  return est;
}

}  // namespace

TEST(ParticlesFile, ParticleLinesReadBackExactly) {
  const PoseEstimate est = three_particles();
  const std::string text = particles_json(est, ParticlesFileContext{});
  const auto j = nlohmann::ordered_json::parse(text);
  const auto& ps = j.at("particles");
  ASSERT_EQ(ps.size(), 3u);
  for (std::size_t i = 0; i < 2; ++i) {
    const Particle& p = est.series.particles[i];
    const auto& e = ps[i];
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(e.at("position")[k].get<double>(), p.pose.translation[k]) << i << " " << k;
    EXPECT_EQ(e.at("orientation")[0].get<double>(), p.pose.rotation.w());
    EXPECT_EQ(e.at("orientation")[1].get<double>(), p.pose.rotation.x());
    EXPECT_EQ(e.at("orientation")[2].get<double>(), p.pose.rotation.y());
    EXPECT_EQ(e.at("orientation")[3].get<double>(), p.pose.rotation.z());
    EXPECT_EQ(e.at("weight").get<double>(), p.weight);
    EXPECT_EQ(e.at("log_likelihood").get<double>(), p.log_likelihood);
    EXPECT_TRUE(e.at("weight").is_number_float());
    EXPECT_EQ(e.at("cluster").get<int>(), static_cast<int>(i));
  }
  EXPECT_TRUE(ps[0].at("position")[2].is_number_float());  // 1e-7
  EXPECT_TRUE(ps[1].at("position")[2].is_number_float());  // 123456.0
  EXPECT_TRUE(ps[2].at("log_likelihood").is_null());       // -inf, as nlohmann writes it
  EXPECT_EQ(ps[2].at("cluster").get<int>(), -1);
  // The same object nlohmann would write, key for key and in order.
  const std::string keys[] = {"position", "orientation", "weight", "log_likelihood", "cluster"};
  std::size_t k = 0;
  for (auto it = ps[1].begin(); it != ps[1].end(); ++it, ++k) EXPECT_EQ(it.key(), keys[k]);
  EXPECT_EQ(k, 5u);
  // One particle per line.
  std::istringstream lines(text);
  std::string line;
  int particle_lines = 0;
  while (std::getline(lines, line)) particle_lines += line.rfind("  {\"position\":", 0) == 0;
  EXPECT_EQ(particle_lines, 3);
  // "particles" keeps its place among the keys (after "input", before "best").
  std::string previous;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() == "particles") {
      EXPECT_EQ(previous, "input");
    }
    if (it.key() == "best") {
      EXPECT_EQ(previous, "particles");
    }
    previous = it.key();
  }
}
