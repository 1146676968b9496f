// Model files: a robot that is not the iCub (it is just another file), and bad files, each
// rejected with an InputError that names the file and the key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "robot_test_util.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/robot/ik.hpp"

namespace ugrasp::robot {
namespace {

using ::testing::HasSubstr;

// A planar 3R arm in radians, with a coupled fourth link and a constraint: small enough to
// check by hand.
const std::string kPlanar = R"(format: ugrasp.robot/1
name: planar
angle_unit: rad
chains:
  arm:
    joints:
      - {name: j1, min: -3, max: 3}
      - {name: j2, min: -2.5, max: 2.5}
      - {name: j3, min: -2.5, max: 2.5}
    links:
      - {a: 0.4, d: 0, alpha: 0, offset: 0, joint: j1}
      - {a: 0.3, d: 0, alpha: 0, offset: 0, joint: j2}
      - {name: wrist, a: 0.1, d: 0, alpha: 0, offset: 0.5, coupling: {j3: 1/2, j2: 0.25},
         bias: 0.1, min: -1, max: 1}
    constraints:
      - {name: sum, coefficients: {j1: 1, j2: 1}, max: 2}
    tool: {translation: [0.05, 0, 0]}
    collision:
      - {name: forearm, frame: j2, link_capsule: {radius: 0.02}}
)";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string error_of(const std::string& yaml, const std::string& label = "bad.yaml") {
  try {
    parse_robot_model(yaml, label);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ModelFile, AnotherRobotIsAnotherFile) {
  const RobotModel m = parse_robot_model(kPlanar, "planar.yaml");
  EXPECT_EQ(m.name, "planar");
  const KinematicChain& c = m.chain("arm");
  ASSERT_EQ(c.num_joints(), 3);
  ASSERT_EQ(c.num_links(), 3);
  const double q1 = 0.3, q2 = -0.7, q3 = 0.9;
  JointVector q(3);
  q << q1, q2, q3;
  const double t3 = 0.5 * q3 + 0.25 * q2 + 0.1 + 0.5;  // coupling + bias + offset
  const double a1 = q1, a2 = q1 + q2, a3 = a2 + t3;
  const Vec3 expected(0.4 * std::cos(a1) + 0.3 * std::cos(a2) + 0.15 * std::cos(a3),
                      0.4 * std::sin(a1) + 0.3 * std::sin(a2) + 0.15 * std::sin(a3), 0.0);
  EXPECT_LT((c.tip(q).translation() - expected).norm(), 1e-15);
  EXPECT_NEAR(rotation_angle(c.tip_pose(q).rotation, Quat(Eigen::AngleAxisd(a3, Vec3::UnitZ()))),
              0.0, 1e-9);
  EXPECT_NEAR(c.max_reach(), 0.85, 1e-15);
  // Link limits of a coupled link and the extra constraint are rows on q.
  ASSERT_EQ(c.all_constraints().size(), 2u);
  EXPECT_EQ(c.all_constraints()[1].name, "link wrist limits");
  EXPECT_NEAR(c.all_constraints()[1].min, -1.1, 1e-15);
  q << 1.5, 1.0, 0.0;  // j1 + j2 = 2.5 > 2
  EXPECT_NEAR(c.constraint_violation(q), 0.5, 1e-15);
  // The planar arm solves planar targets with its constraints.
  JointVector goal(3);
  goal << 0.2, 0.8, 0.4;
  const IkResult res = solve_ik(c, c.tip_pose(goal));
  ASSERT_TRUE(res.solved());
  EXPECT_TRUE(c.is_feasible(res.solutions[0].joints));
  EXPECT_LT(res.solutions[0].position_error, 1e-5);
}

TEST(ModelFile, BundledIcubLoads) {
  const RobotModel& m = test::icub();
  EXPECT_EQ(m.name, "iCub");
  EXPECT_THAT(m.file, HasSubstr("icub.yaml"));
  EXPECT_EQ(m.chains.size(), 8u);
  EXPECT_EQ(m.hands.size(), 2u);
  EXPECT_EQ(m.cameras.size(), 2u);
  EXPECT_NE(m.find_chain("right_arm"), nullptr);
  EXPECT_EQ(m.find_chain("right_arm_v3"), nullptr);
  EXPECT_EQ(m.chain("right_hand.thumb").num_links(), 5);
  EXPECT_THAT([&] { return error_of(""); }(), HasSubstr("not a YAML mapping"));
  try {
    m.chain("torso");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no chain 'torso'"));
    EXPECT_THAT(e.what(), HasSubstr("right_arm, left_arm"));
  }
}

TEST(ModelFile, MissingKeysAreNamed) {
  EXPECT_THAT(error_of(replace(kPlanar, "{a: 0.3, d: 0,", "{a: 0.3,")),
              HasSubstr("bad.yaml: chains.arm.links[1].d: missing"));
  EXPECT_THAT(error_of(replace(kPlanar, "format: ugrasp.robot/1\n", "")),
              HasSubstr("bad.yaml: format: missing"));
  EXPECT_THAT(error_of(replace(kPlanar, "angle_unit: rad\n", "")),
              HasSubstr("angle_unit: missing"));
  EXPECT_THAT(error_of(replace(kPlanar, "{name: j2, min: -2.5,", "{name: j2,")),
              HasSubstr("chains.arm.joints[1].min: missing"));
  EXPECT_THAT(error_of(replace(kPlanar, ", joint: j1}", "}")),
              HasSubstr("chains.arm.links[0].joint: missing"));
  EXPECT_THAT(error_of(replace(kPlanar, "{name: wrist, ", "{")),
              HasSubstr("chains.arm.links[2].name: missing"));
  EXPECT_THAT(error_of(replace(kPlanar, "{name: sum, coefficients: {j1: 1, j2: 1}, max: 2}",
                               "{name: sum, coefficients: {j1: 1, j2: 1}}")),
              HasSubstr("chains.arm.constraints[0].min: missing"));
}

TEST(ModelFile, MalformedValuesAreNamed) {
  EXPECT_THAT(error_of(replace(kPlanar, "{a: 0.3, d: 0,", "{a: 0.3, d: abc,")),
              HasSubstr("chains.arm.links[1].d: 'abc' is not a number"));
  EXPECT_THAT(error_of(replace(kPlanar, "{a: 0.3, d: 0,", "{a: 0.3, d: inf,")),
              HasSubstr("chains.arm.links[1].d: must be finite"));
  EXPECT_THAT(error_of(replace(kPlanar, "{a: 0.3, d: 0,", "{a: 0.3, d: [1, 2],")),
              HasSubstr("chains.arm.links[1].d: must be a number"));
  EXPECT_THAT(error_of(replace(kPlanar, "j3: 1/2", "j3: 1/0")),
              HasSubstr("coupling.j3: '1/0' is not a number"));
  EXPECT_THAT(error_of(replace(kPlanar, "angle_unit: rad", "angle_unit: grad")),
              HasSubstr("angle_unit: must be deg or rad"));
  EXPECT_THAT(error_of(replace(kPlanar, "format: ugrasp.robot/1", "format: ugrasp.robot/2")),
              HasSubstr("is not ugrasp.robot/1"));
  EXPECT_THAT(
      error_of(replace(kPlanar, "{name: j1, min: -3, max: 3}", "{name: j1, min: 3, max: -3}")),
      HasSubstr("chains.arm.joints[0]: min > max"));
  EXPECT_THAT(error_of(replace(kPlanar, "joint: j1}", "joint: j9}")),
              HasSubstr("chains.arm.links[0].joint: 'j9' is not a joint of this chain"));
  EXPECT_THAT(error_of(replace(kPlanar, "coupling: {j3: 1/2,", "coupling: {j7: 1/2,")),
              HasSubstr("chains.arm.links[2].coupling.j7: not a joint of this chain"));
  EXPECT_THAT(error_of(replace(kPlanar, "{name: j2,", "{name: j1,")),
              HasSubstr("chains.arm.joints[1].name: duplicate joint 'j1'"));
  EXPECT_THAT(error_of(replace(kPlanar, "tool: {translation: [0.05, 0, 0]}",
                               "tool: {rotation: [[1, 0, 0], [0, 1, 0], [0, 0.5, 1]]}")),
              HasSubstr("chains.arm.tool.rotation: is not a rotation matrix"));
  EXPECT_THAT(error_of(replace(kPlanar, "tool: {translation: [0.05, 0, 0]}",
                               "tool: {translation: [0.05, 0]}")),
              HasSubstr("chains.arm.tool.translation: must have 3 numbers, has 2"));
  EXPECT_THAT(error_of(replace(kPlanar, "frame: j2,", "frame: elbow,")),
              HasSubstr("chains.arm.collision[0].frame: 'elbow' is not base, tip or a link name"));
  EXPECT_THAT(error_of(replace(kPlanar, "radius: 0.02", "radius: -0.02")),
              HasSubstr("chains.arm.collision[0].link_capsule.radius: must be > 0"));
  EXPECT_THAT(error_of(replace(kPlanar, "    joints:", "    joints: 3\n    old:")),
              HasSubstr("unknown key"));
  EXPECT_THAT(error_of("format: [unclosed"), HasSubstr("bad.yaml: line 1"));
  EXPECT_THAT(error_of(replace(kPlanar, "joint: j1}", "joint: *nowhere}")), HasSubstr("bad.yaml"));
}

TEST(ModelFile, UnknownKeysAreErrors) {
  EXPECT_THAT(error_of(replace(kPlanar, "{a: 0.3, d: 0,", "{a: 0.3, dd: 1, d: 0,")),
              HasSubstr("chains.arm.links[1].dd: unknown key (allowed: name, a, d, alpha"));
  EXPECT_THAT(error_of(kPlanar + "extra: 1\n"), HasSubstr("extra: unknown key"));
  EXPECT_THAT(error_of(replace(kPlanar, "    tool:", "    tolerance: 1\n    tool:")),
              HasSubstr("chains.arm.tolerance: unknown key"));
}

TEST(ModelFile, HandAndCameraErrors) {
  std::string icub_text;
  {
    std::ifstream in(test::icub_path());
    icub_text.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_FALSE(icub_text.empty());
  EXPECT_THAT(error_of(replace(icub_text, "closed: [0, 90, 50, 50, 50, 60, 50, 70, 150]",
                               "closed: [0, 90, 50, 50, 50, 60, 50, 70]")),
              HasSubstr("hands.right_hand.postures.closed: must have 9 numbers, has 8"));
  EXPECT_THAT(error_of(replace(icub_text, "closed: [0, 90, 50, 50, 50, 60, 50, 70, 150]",
                               "closed: [0, 90, 50, 50, 50, 60, 50, 70, 300]")),
              HasSubstr("hands.right_hand.postures.closed[8]: outside the limits of motor pinky"));
  EXPECT_THAT(error_of(replace(icub_text, "arm: right_arm", "arm: right_leg")),
              HasSubstr("hands.right_hand.arm: 'right_leg' is not a chain of this model"));
  EXPECT_THAT(error_of(replace(icub_text, "chain: left_eye", "chain: middle_eye")),
              HasSubstr("cameras.left.chain: 'middle_eye' is not a chain of this model"));
  EXPECT_THAT(error_of(replace(icub_text, "    fx: 443.59549\n", "")),
              HasSubstr("cameras.left.fx: missing"));
  EXPECT_THAT(error_of(replace(icub_text, "width: 640", "width: 640.5")),
              HasSubstr("cameras.left.width: must be a whole number"));
  EXPECT_THAT(error_of(replace(icub_text, "[0.0, 1.0, 0.0, -0.0118]", "[0.0, 1.0, 0.1, -0.0118]")),
              HasSubstr("hands.right_hand.fingers.middle.base.matrix: is not a rotation matrix"));
  EXPECT_THAT(error_of(replace(icub_text, "{name: metacarpal, a: 0.0210, d: 0.0056,",
                               "{name: metacarpal, a: 0.0210,")),
              HasSubstr("hands.right_hand.fingers.thumb.links[1].d: missing"));
}

TEST(ModelFile, MissingFile) {
  try {
    load_robot_model("/nonexistent/robot.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/robot.yaml: cannot read"));
  }
  // A directory opens as an empty stream: it must not be reported as a malformed model.
  try {
    load_robot_model(UGRASP_DATA_DIR);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(std::string(UGRASP_DATA_DIR) + ": not a regular file"));
  }
}

}  // namespace
}  // namespace ugrasp::robot
