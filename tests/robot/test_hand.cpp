// The iCub hands: fingertips against docs/design.md "iCub facts"'s derived table, the motor
// coupling, mirroring, postures, closing, and collision geometry.
#include <gtest/gtest.h>

#include "robot_test_util.hpp"
#include "ugrasp/core/error.hpp"
#include "ugrasp/core/random.hpp"

namespace ugrasp::robot {
namespace {

using test::degrees;
using test::icub;
using test::kDeg;

// Fingertip (mm, hand frame) with every DH link angle at 0.
Vec3 tip_at_zero_links(const Hand& hand, const char* finger) {
  const auto& chain = hand.fingers().at(hand.finger_index(finger)).chain;
  FrameList f;
  chain.frames_from_link_angles(JointVector::Zero(chain.num_links()), f);
  return 1000.0 * f.back().translation();
}

TEST(IcubHand, Structure) {
  const Hand& h = icub().hand("right_hand");
  EXPECT_EQ(h.arm_chain(), "right_arm");
  EXPECT_EQ(h.num_motors(), 9);
  ASSERT_EQ(h.num_fingers(), 5);
  const char* names[] = {"thumb", "index", "middle", "ring", "little"};
  const int links[] = {5, 4, 3, 4, 4};  // thumb 4 active + 1 fixed; 19 physical joints in all
  int physical = 0;
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(h.fingers()[i].name, names[i]);
    EXPECT_EQ(h.fingers()[i].chain.num_links(), links[i]);
    EXPECT_EQ(h.fingers()[i].chain.num_joints(), 9);  // driven by the 9 motors
    physical += links[i];
  }
  EXPECT_EQ(physical - 1, 19);
  EXPECT_EQ(h.motors()[8].name, "pinky");
  EXPECT_NEAR(h.upper()[8], 250 * kDeg, 1e-15);
  EXPECT_NEAR(h.lower()[1], 10 * kDeg, 1e-15);
}

TEST(IcubHand, FingertipsAtZeroMatchTheDerivedTable) {
  const Hand& h = icub().hand("right_hand");
  struct Case {
    const char* finger;
    Vec3 mm;
  };
  for (const Case& c : {Case{"index", {73.86, -60.14, -7.93}}, Case{"middle", {87.1, -8.3, -11.8}},
                        Case{"ring", {75.74, 35.67, -8.96}}, Case{"little", {67.22, 49.27, -7.29}},
                        Case{"thumb", {17.38, -87.06, 4.24}}}) {
    SCOPED_TRACE(c.finger);
    EXPECT_LT((tip_at_zero_links(h, c.finger) - c.mm).cwiseAbs().maxCoeff(), 0.01);
  }
}

TEST(IcubHand, MotorCoupling) {
  const Hand& h = icub().hand("right_hand");
  const JointVector m = degrees({30, 40, 20, 60, 15, 80, 25, 70, 150});
  const auto angles = [&](const char* f) -> JointVector {
    return h.fingers()[h.finger_index(f)].chain.link_angles(m) / kDeg;
  };
  const JointVector thumb = angles("thumb"), index = angles("index"), middle = angles("middle"),
                    ring = angles("ring"), little = angles("little");
  // thumb [m1, fixed 0, m2, m3/2, m3/2]
  EXPECT_NEAR(thumb[0], 40, 1e-12);
  EXPECT_NEAR(thumb[1], 0, 1e-12);
  EXPECT_NEAR(thumb[2], 20, 1e-12);
  EXPECT_NEAR(thumb[3], 30, 1e-12);
  EXPECT_NEAR(thumb[4], 30, 1e-12);
  // index [(60 - m0)/3, m4, m5/2, m5/2]
  EXPECT_NEAR(index[0], 10, 1e-12);
  EXPECT_NEAR(index[1], 15, 1e-12);
  EXPECT_NEAR(index[2], 40, 1e-12);
  EXPECT_NEAR(index[3], 40, 1e-12);
  // middle [m6, m7/2, m7/2]
  EXPECT_NEAR(middle[0], 25, 1e-12);
  EXPECT_NEAR(middle[1], 35, 1e-12);
  EXPECT_NEAR(middle[2], 35, 1e-12);
  // ring, little [(60 - m0)/3, m8/3, m8/3, m8/3]
  for (const JointVector* f : {&ring, &little}) {
    EXPECT_NEAR((*f)[0], 10, 1e-12);
    for (int i = 1; i < 4; ++i) EXPECT_NEAR((*f)[i], 50, 1e-12);
  }
}

TEST(IcubHand, AbductionAndOpposition) {
  const Hand& h = icub().hand("right_hand");
  // hand_finger = 0 -> abduction links at 20 deg: fingers parallel (docs/design.md "iCub facts"
  // derived tips).
  const JointVector parallel = JointVector::Zero(9);
  struct Case {
    const char* finger;
    Vec3 mm;
  };
  for (const Case& c : {Case{"index", {81.51, -33.72, -10.24}}, Case{"ring", {81.05, 8.68, -11.32}},
                        Case{"little", {72.06, 24.66, -9.44}}}) {
    SCOPED_TRACE(c.finger);
    const Vec3 tip = 1000.0 * h.fingertip(h.finger_index(c.finger), parallel);
    EXPECT_LT((tip - c.mm).cwiseAbs().maxCoeff(), 0.01);
  }
  // Thumb opposed (oppose = 90 deg, flexion 0): (-21.24, -3.65, 83.85) mm, toward +z.
  const Vec3 thumb = 1000.0 * h.fingertip(0, degrees({0, 90, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_LT((thumb - Vec3(-21.24, -3.65, 83.85)).cwiseAbs().maxCoeff(), 0.01);
}

TEST(IcubHand, LeftHandMirrorsRight) {
  const Hand& r = icub().hand("right_hand");
  const Hand& l = icub().hand("left_hand");
  EXPECT_EQ(l.arm_chain(), "left_arm");
  const Eigen::DiagonalMatrix<double, 3> mirror(1, 1, -1);
  Rng rng(3);
  for (int k = 0; k < 100; ++k) {
    JointVector m(9);
    for (int j = 0; j < 9; ++j) m[j] = rng.uniform(r.lower()[j], r.upper()[j]);
    for (int f = 0; f < 5; ++f) {
      FrameList fr, fl;
      r.finger_frames(f, m, fr);
      l.finger_frames(f, m, fl);
      for (std::size_t i = 0; i < fr.size(); ++i)
        EXPECT_LT((fl[i].translation() - mirror * fr[i].translation()).norm(), 1e-12);
    }
  }
  const auto& rp = std::get<Box>(r.palm_collision()[0].geometry);
  const auto& lp = std::get<Box>(l.palm_collision()[0].geometry);
  EXPECT_LT((lp.pose.translation - mirror * rp.pose.translation).norm(), 1e-15);
}

TEST(IcubHand, PosturesAndClosing) {
  const Hand& h = icub().hand("right_hand");
  const JointVector open = h.posture("open"), closed = h.posture("closed");
  EXPECT_EQ(open, degrees({20, 10, 10, 10, 10, 10, 10, 10, 10}));
  EXPECT_EQ(h.posture("pregrasp"), degrees({0, 90, 10, 10, 10, 10, 10, 10, 10}));
  EXPECT_EQ(closed, degrees({0, 90, 50, 50, 50, 60, 50, 70, 150}));
  EXPECT_THROW(h.posture("fist"), std::out_of_range);
  for (const auto& p : h.postures())
    for (int j = 0; j < 9; ++j) {
      EXPECT_GE(p.motors[j], h.lower()[j]);
      EXPECT_LE(p.motors[j], h.upper()[j]);
    }
  EXPECT_EQ(Hand::interpolate(open, closed, 0.0), open);
  EXPECT_LT((Hand::interpolate(open, closed, 1.0) - closed).norm(), 1e-15);
  // Closing curls the four fingers over the palm side (+z for the right hand): the tips move
  // back toward the wrist (-x) all the way, and end well above the palm surface (z = 0).
  // (Ring and little curl past vertical - 150 deg of pinky tendon - so their z is not monotonic.)
  for (const char* f : {"index", "middle", "ring", "little"}) {
    SCOPED_TRACE(f);
    const int i = h.finger_index(f);
    const Vec3 start = h.fingertip(i, open);
    double last_x = start.x();
    for (double s = 0.125; s <= 1.0001; s += 0.125) {
      const Vec3 tip = h.fingertip(i, Hand::interpolate(open, closed, s));
      EXPECT_LT(tip.x(), last_x);
      EXPECT_GT(tip.z(), start.z());
      last_x = tip.x();
    }
    EXPECT_GT(h.fingertip(i, closed).z(), 0.03);
    EXPECT_LT(start.z(), 0.01);
  }
  // The thumb swings from the index side (-y) across toward the fingers while rising to +z.
  double last_y = h.fingertip(0, open).y();
  for (double s = 0.125; s <= 1.0001; s += 0.125) {
    const Vec3 tip = h.fingertip(0, Hand::interpolate(open, closed, s));
    EXPECT_GT(tip.y(), last_y);
    EXPECT_GT(tip.z(), 0.015);
    last_y = tip.y();
  }
}

TEST(IcubHand, CollisionGeometry) {
  const Hand& h = icub().hand("right_hand");
  ASSERT_EQ(h.palm_collision().size(), 1u);
  const auto& palm = std::get<Box>(h.palm_collision()[0].geometry);
  EXPECT_LT((palm.size - Vec3(0.0788, 0.067, 0.0297)).norm(), 1e-15);
  // col_RightHandPalm's bounds in the palm frame (data/robots/icub.yaml): palm surface 3 mm
  // above z = 0, back of the hand at -26.7 mm, front face at x = 6.7 mm, before the fingers'
  // flexion axes.
  EXPECT_NEAR(palm.pose.translation.z() + 0.5 * palm.size.z(), 0.0030, 1e-12);
  EXPECT_NEAR(palm.pose.translation.z() - 0.5 * palm.size.z(), -0.0267, 1e-12);
  EXPECT_NEAR(palm.pose.translation.x() + 0.5 * palm.size.x(), 0.0067, 1e-12);
  Rng rng(9);
  for (int f = 0; f < h.num_fingers(); ++f) {
    const auto& chain = h.fingers()[f].chain;
    const std::size_t phalanges = f == 0 ? 4u : 3u;  // thumb also has its metacarpal
    ASSERT_EQ(chain.collision().size(), phalanges);
    for (int k = 0; k < 10; ++k) {
      JointVector m(9);
      for (int j = 0; j < 9; ++j) m[j] = rng.uniform(h.lower()[j], h.upper()[j]);
      FrameList fr;
      h.finger_frames(f, m, fr);
      for (const auto& s : chain.collision()) {
        const auto& cap = std::get<Capsule>(s.geometry);
        EXPECT_DOUBLE_EQ(cap.radius, 0.0065);
        EXPECT_LT((fr[s.frame] * cap.a - fr[s.frame - 1].translation()).norm(), 1e-12);
        EXPECT_LT((fr[s.frame] * cap.b - fr[s.frame].translation()).norm(), 1e-12);
        // Phalanx length = DH a of the link.
        EXPECT_NEAR((cap.b - cap.a).norm(),
                    std::hypot(chain.links()[s.frame - 1].a, chain.links()[s.frame - 1].d), 1e-15);
      }
    }
  }
}

TEST(IcubModel, Cameras) {
  const Camera& left = icub().camera("left");
  EXPECT_EQ(left.chain, "left_eye");
  EXPECT_EQ(left.intrinsics.width, 640);
  EXPECT_EQ(left.intrinsics.height, 480);
  EXPECT_DOUBLE_EQ(left.intrinsics.fx, 443.59549);
  EXPECT_DOUBLE_EQ(left.intrinsics.cy, 207.652054);
  ASSERT_EQ(left.intrinsics.distortion.size(), 4u);
  EXPECT_DOUBLE_EQ(left.intrinsics.distortion[3], 2.6147302026114336e-05);
  const Camera& right = icub().camera("right");
  EXPECT_EQ(right.chain, "right_eye");
  EXPECT_DOUBLE_EQ(right.intrinsics.fx, 446.30787465601099);
  EXPECT_DOUBLE_EQ(right.intrinsics.distortion[0], -0.32616218659596552);
  EXPECT_THROW(icub().camera("middle"), InputError);
}

}  // namespace
}  // namespace ugrasp::robot
