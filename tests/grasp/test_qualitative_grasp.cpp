// The paper's qualitative result of §5.3.2 on clouds from the synthetic generator: what the
// robust score (Eq. 7) chooses for an upright cylinder seen from the front, against the
// single-estimate choice (the best grasp at the best particle). The box (§5.3.1) and the ball
// (§5.3.3) are not reproduced: docs/grasp.md says why. "Slow": six grasp plans, left out of the
// sanitizer run (the CLI tests run the same code under it).
#include <gtest/gtest.h>

#include <cstdio>

#include "grasp_test_util.hpp"
#include "ugrasp/estimate/estimate.hpp"
#include "ugrasp/grasp/grasp_planner.hpp"
#include "ugrasp/io/object_file.hpp"
#include "ugrasp/synth/synthetic_cloud.hpp"

namespace ugrasp::grasp {
namespace {

const Vec3 kLeftEye(-0.0564, -0.034, 0.34685);  // the iCub's left camera at the home posture
const EnvironmentBox kTable{"table", Pose(Quat::Identity(), Vec3(-0.45, 0.0, -0.165)),
                            Vec3(0.6, 1.2, 0.03)};
const std::vector<double> kStart{0, 0, 0, -0.52, 0.52, 0, 0.79, 0, 0, 0};

struct Choice {
  GraspPlan robust, single;
};

// A cloud of `object` at `truth` seen from the left eye, most points on the surface facing the
// eye (the paper's clouds: seen from the front, §5.3), its estimate, and both choices.
Choice choose(const std::string& object_file, const Pose& truth, std::uint64_t seed, int points) {
  const auto object =
      io::load_object_file(std::string(UGRASP_DATA_DIR) + "/objects/" + object_file);
  synth::SynthOptions so;
  so.points = points;
  so.sigma = 0.005;
  so.seed = seed;
  so.bias.direction = truth.rotation.conjugate() * (kLeftEye - truth.translation).normalized();
  so.bias.direction_strength = 3.0;
  so.bias.view_strength = 2.0;
  const auto cloud =
      std::visit([&](const auto& s) { return synth::make_synthetic_cloud(s, truth, kLeftEye, so); },
                 object.shape);
  estimate::EstimateOptions eo;
  eo.series.seed = seed;
  const auto est = std::visit(
      [&](const auto& s) { return estimate::estimate_pose(s, cloud.points, kLeftEye, eo); },
      object.shape);
  GraspProblem pb{.robot = &test::icub(),
                  .arm_chain = "right_arm",
                  .hand = "right_hand",
                  .object = object.shape,
                  .particles = est.series.particles,
                  .most_likely = est.series.best.pose,
                  .environment = {kTable},
                  .start_joints = kStart};
  GraspPlannerOptions o;
  Choice c;
  c.robust = plan_grasps(pb, o);
  o.mode = ScoreMode::kBestParticle;
  c.single = plan_grasps(pb, o);
  return c;
}

void print(const char* name, const GraspPlan& p) {
  std::printf("%s: sampled %d unreachable %d colliding %d scored %d\n", name, p.counts.sampled,
              p.counts.unreachable, p.counts.colliding, p.counts.scored);
  for (std::size_t i = 0; i < p.grasps.size() && i < 5; ++i)
    std::printf("  %-12s roll %.2f standoff %.3f lateral %+.3f score %.3f\n",
                p.grasps[i].pose.direction.c_str(), p.grasps[i].pose.roll,
                p.grasps[i].pose.standoff, p.grasps[i].pose.lateral, p.grasps[i].score);
}

// The robust score of the pose the single-estimate mode chose.
double robust_score_of(const GraspPlan& robust, const Grasp& chosen) {
  for (const auto& g : robust.grasps)
    if ((g.pose.palm.translation - chosen.pose.palm.translation).norm() < 1e-12 &&
        g.pose.palm.rotation.isApprox(chosen.pose.palm.rotation, 1e-12))
      return g.score;
  return -1.0;
}

TEST(QualitativeGrasp, UprightCylinderSeenFromTheFrontIsTakenFromTheSideSlow) {
  // §5.3.2: the glue stick standing on the table, seen from the front; the estimate is least
  // sure of its height, and the side grasps, which tolerate a vertical error, win.
  int differ = 0;
  for (std::uint64_t seed : {1, 2, 3, 4, 5, 6}) {
    SCOPED_TRACE(seed);
    const Choice c =
        choose("glue_stick.yaml", Pose(Quat::Identity(), Vec3(-0.30, 0.10, -0.10)), seed, 18);
    print("robust", c.robust);
    print("single", c.single);
    ASSERT_FALSE(c.robust.grasps.empty());
    ASSERT_FALSE(c.single.grasps.empty());
    const Grasp& best = c.robust.grasps[0];
    EXPECT_EQ(best.pose.direction.rfind("side", 0), 0u);
    EXPECT_GT(best.score, 0.0);
    // Every cap grasp scores below the best side grasp.
    for (const auto& g : c.robust.grasps)
      if (g.pose.direction.find("cap") != std::string::npos) {
        EXPECT_LT(g.score, best.score);
      }
    const double single_choice_score = robust_score_of(c.robust, c.single.grasps[0]);
    ASSERT_GE(single_choice_score, 0.0);
    EXPECT_LE(single_choice_score, best.score);
    if (single_choice_score < best.score) ++differ;
  }
  // The single estimate does not always pick the robust grasp (measured: seeds 4 and 6 of 6).
  EXPECT_GE(differ, 1);
}

}  // namespace
}  // namespace ugrasp::grasp
