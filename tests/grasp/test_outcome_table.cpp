// What the simulated iCub hand grasps: the outcome table of docs/grasp.md ("What the iCub model
// grasps, measured") and the geometry that explains the box's row.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>

#include "grasp_test_util.hpp"

namespace ugrasp::grasp {
namespace {

using test::right_hand;

// The object pose of the other simulation tests (rotated, away from the origin).
const Pose kObjectPose(Quat(Eigen::AngleAxisd(0.7, Vec3(0.2, -0.5, 1.0).normalized())),
                       Vec3(-0.31, 0.12, 0.04));

// Outcome counts (GraspTest order) over the sampled hand poses of docs/grasp.md's table:
// default directions and rolls, standoffs 12, 20, 30 mm, lateral offsets -2..+2 cm.
std::array<int, 5> outcome_counts(const AnyShape& shape, const SimulationOptions& so, int& poses) {
  HandPoseOptions ho;
  ho.standoffs = {0.012, 0.02, 0.03};
  ho.lateral_offsets = {-0.02, -0.01, 0.0, 0.01, 0.02};
  const GraspSimulator sim(right_hand(), shape, {}, so);
  std::array<int, 5> n{};
  const auto candidates = sample_hand_poses(shape, kObjectPose, *right_hand().grasp(), ho);
  poses = int(candidates.size());
  for (const auto& p : candidates) ++n[static_cast<int>(sim.simulate(p.palm, kObjectPose).failed)];
  return n;
}

struct Row {
  const char* name;
  AnyShape shape;
  std::array<int, 5> expected;  // none, penetration, no contact, timing, force closure
  int poses;
};

void check_table(const std::vector<Row>& rows, const SimulationOptions& so) {
  for (const auto& row : rows) {
    SCOPED_TRACE(row.name);
    int poses = 0;
    const auto n = outcome_counts(row.shape, so, poses);
    std::printf("| %s | %d | %d | %d | %d | %d |\n", row.name, n[0], n[1], n[4], n[3], poses);
    EXPECT_EQ(poses, row.poses);
    for (int t = 0; t < 5; ++t)
      EXPECT_EQ(n[t], row.expected[t]) << to_string(static_cast<GraspTest>(t));
  }
}

TEST(OutcomeTable, SampledPosesAtOnePoseSlow) {
  // docs/grasp.md's table, measured with this test.
  check_table({{"box", test::paper_box(), {0, 180, 0, 12, 168}, 360},
               {"glue stick", Cylinder(0.014, 0.1), {32, 200, 0, 32, 336}, 600},
               {"ball", Sphere(0.02), {112, 112, 0, 528, 88}, 840}},
              {});
}

TEST(OutcomeTable, SampledPosesAtOnePosePerMotorSlow) {
  SimulationOptions so;
  so.closing = ClosingModel::kPerMotor;
  check_table({{"box", test::paper_box(), {0, 180, 0, 4, 176}, 360},
               {"glue stick", Cylinder(0.014, 0.1), {32, 200, 0, 32, 336}, 600},
               {"ball", Sphere(0.02), {112, 112, 0, 528, 88}, 840}},
              so);
}

TEST(OutcomeTable, SampledPosesAtOnePoseStopWholeFingerSlow) {
  SimulationOptions so;
  so.closing = ClosingModel::kWholeFinger;
  check_table({{"box", test::paper_box(), {0, 180, 0, 4, 176}, 360},
               {"glue stick", Cylinder(0.014, 0.1), {32, 200, 0, 48, 320}, 600},
               {"ball", Sphere(0.02), {112, 112, 0, 528, 88}, 840}},
              so);
}

TEST(OutcomeTable, PalmEndsBeforeTheFingerFlexionAxes) {
  // The palm box (col_RightHandPalm's bounds in the palm frame) stops short of the fingers'
  // first flexion axes, as the palm mesh does: a finger's proximal phalanx starts outside it.
  const auto bodies = posed_hand(right_hand(), Pose(), right_hand().posture("pregrasp"));
  double palm_front = -1.0;
  for (const auto& b : bodies)
    if (const auto* box = std::get_if<WorldBox>(&b.geometry))
      palm_front = box->pose.translation.x() + 0.5 * box->size.x();
  EXPECT_NEAR(palm_front, 0.0067, 1e-4);
  int fingers = 0;
  for (const auto& b : bodies)
    if (b.name.ends_with("_proximal") && !b.name.starts_with("thumb")) {
      const auto& c = std::get<WorldCapsule>(b.geometry);
      EXPECT_GT(c.a.x() - c.radius, palm_front) << b.name;
      ++fingers;
    }
  EXPECT_EQ(fingers, 4);
}

// Successes of the box over a dense placement grid: palm 0..60 mm from the face, the grasp
// centre -40..+40 mm along the closing axis, 4 mm steps (16 x 21 = 336 placements).
int grid_successes(const GraspSimulator& sim, const AnyShape& box, const Vec3& approach,
                   const Vec3& closing) {
  int n = 0;
  for (int i = 0; i <= 15; ++i)
    for (int j = -10; j <= 10; ++j)
      n += sim.succeeds(test::hand_pose(box, approach, closing, 0.004 * i, 0.004 * j), Pose());
  return n;
}

TEST(OutcomeTable, NoPlacementOfTheHandHoldsTheBoxAcrossItsNarrowSideSlow) {
  // docs/grasp.md: no standoff or offset the candidate generator could choose would grasp
  // the 35 mm side; only one front placement across the 55 mm side holds it, at its edges (two
  // with the per-motor closing).
  const AnyShape box = test::paper_box();
  const GraspSimulator sim(right_hand(), box);
  EXPECT_EQ(grid_successes(sim, box, -Vec3::UnitZ(), Vec3::UnitY()), 0);  // top, across 35
  EXPECT_EQ(grid_successes(sim, box, -Vec3::UnitZ(), Vec3::UnitX()), 0);  // top, across 55
  EXPECT_EQ(grid_successes(sim, box, -Vec3::UnitX(), Vec3::UnitY()), 0);  // side, across 35
  EXPECT_EQ(grid_successes(sim, box, -Vec3::UnitY(), Vec3::UnitZ()), 0);  // front, across 85
  EXPECT_EQ(grid_successes(sim, box, -Vec3::UnitY(), Vec3::UnitX()), 1);  // front, across 55
  // Thinner boxes, top grasp across the thin side: no better.
  for (const auto& [thin, expected] :
       std::vector<std::pair<double, int>>{{0.03, 0}, {0.025, 0}, {0.02, 1}, {0.015, 1}}) {
    const AnyShape slab = Box(Vec3(0.055, thin, 0.085));
    EXPECT_EQ(
        grid_successes(GraspSimulator(right_hand(), slab), slab, -Vec3::UnitZ(), Vec3::UnitY()),
        expected)
        << thin;
  }
}

TEST(OutcomeTable, NoBoxWidthIsHeldFromTheTopSlow) {
  // docs/grasp.md: the top grasp across widths 20-75 mm (55 mm deep, 85 or 60 mm tall), palm
  // 0-80 mm above the top face, offsets -48..+48 mm along the closing axis (525 placements):
  // successes and the poses that pass force closure but fail the timing test, measured.
  struct Case {
    double height, width;
    int success, timing;
  };
  for (const Case& c : std::vector<Case>{{0.085, 0.02, 1, 2},
                                         {0.085, 0.035, 0, 1},
                                         {0.085, 0.055, 0, 0},
                                         {0.085, 0.075, 0, 0},
                                         {0.06, 0.02, 0, 10},
                                         {0.06, 0.035, 0, 6},
                                         {0.06, 0.055, 0, 1},
                                         {0.06, 0.075, 0, 0}}) {
    const AnyShape box = Box(Vec3(0.055, c.width, c.height));
    const GraspSimulator sim(right_hand(), box);
    int success = 0, timing = 0;
    for (int i = 0; i <= 20; ++i)
      for (int j = -12; j <= 12; ++j) {
        const GraspOutcome o = sim.simulate(
            test::hand_pose(box, -Vec3::UnitZ(), Vec3::UnitY(), 0.004 * i, 0.004 * j), Pose());
        success += o.success;
        timing += o.failed == GraspTest::kContactTiming;
      }
    std::printf("box 55 x %.0f x %.0f mm: %d successes, %d timing failures of 525\n", 1e3 * c.width,
                1e3 * c.height, success, timing);
    EXPECT_EQ(success, c.success) << c.width << " " << c.height;
    EXPECT_EQ(timing, c.timing) << c.width << " " << c.height;
  }
}

TEST(OutcomeTable, OnTheBoxTheThumbTouchesFarBeyondTheFingers) {
  // Top grasp across the 35 mm side, palm 12 mm above the top face: the opposed thumb (86 mm
  // long, standing out of the palm) meets the near face about 75 mm from the palm plane, the
  // fingers meet the far top edge about 12 mm from it. The two sides' contacts are ~60 mm
  // apart along the approach, far outside any friction cone: no force closure.
  const AnyShape box = test::paper_box();
  const GraspSimulator sim(right_hand(), box);
  const Pose palm = test::hand_pose(box, -Vec3::UnitZ(), Vec3::UnitY(), 0.012, 0.0);
  const GraspOutcome o = sim.simulate(palm, Pose());
  EXPECT_EQ(o.failed, GraspTest::kForceClosure);
  double thumb_depth = 0.0, finger_depth = 1.0;
  for (const auto& c : o.contacts) {
    const double depth = palm.inverse_apply(c.point).z();  // along the approach
    if (c.finger == 0) {
      EXPECT_LT(c.normal.y(), -0.99) << c.body;  // the near face
      thumb_depth = std::max(thumb_depth, depth);
    } else if (c.finger > 0) {
      EXPECT_NEAR(c.point.y(), 0.0175, 1e-6) << c.body;  // on the far face's edge
      finger_depth = std::min(finger_depth, depth);
    }
  }
  std::printf("thumb contact %.1f mm, finger contacts from %.1f mm from the palm plane\n",
              thumb_depth * 1000, finger_depth * 1000);
  EXPECT_GT(thumb_depth, 0.07);
  EXPECT_LT(finger_depth, 0.015);
}

}  // namespace
}  // namespace ugrasp::grasp
