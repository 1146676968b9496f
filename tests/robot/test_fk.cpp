// Forward kinematics and Jacobians of the bundled iCub model against docs/design.md "iCub facts"'s
// derived vectors, an independent 4x4 DH product, and finite differences.
#include <gtest/gtest.h>

#include <cmath>

#include "robot_test_util.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/robot/ik.hpp"

namespace ugrasp::robot {
namespace {

using test::degrees;
using test::icub;
using test::kDeg;

Mat3 rows(std::initializer_list<std::initializer_list<double>> r) {
  Mat3 m;
  int i = 0;
  for (const auto& row : r) {
    int j = 0;
    for (double v : row) m(i, j++) = v;
    ++i;
  }
  return m;
}

JointVector zeros(const KinematicChain& c) { return JointVector::Zero(c.num_joints()); }

// The palm frame at q = 0: x down, y back, z left (docs/design.md "iCub facts" "Root frame").
const Mat3 kPalmAtZero = rows({{0, 1, 0}, {0, 0, -1}, {-1, 0, 0}});

TEST(IcubFk, RightArmV2PalmAtZero) {
  const Transform t = icub().chain("right_arm").tip(zeros(icub().chain("right_arm")));
  EXPECT_NEAR(t.translation().x(), -0.01082, 5e-6);
  EXPECT_NEAR(t.translation().y(), 0.08414, 5e-6);
  EXPECT_NEAR(t.translation().z(), -0.18078, 5e-6);
  EXPECT_LT((t.linear() - kPalmAtZero).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(IcubFk, RightArmV2HomePosture) {
  // demoRedBall home_arm (-30, 30, 0, 45, 0, 0, 0) deg, torso 0.
  const JointVector q = degrees({0, 0, 0, -30, 30, 0, 45, 0, 0, 0});
  const Transform t = icub().chain("right_arm").tip(q);
  EXPECT_NEAR(t.translation().x(), -0.30433, 5e-6);
  EXPECT_NEAR(t.translation().y(), 0.20234, 5e-6);
  EXPECT_NEAR(t.translation().z(), 0.02591, 5e-6);
  const Mat3 expected =
      rows({{-0.9554, 0.1809, -0.2333}, {0.2741, 0.2504, -0.9285}, {-0.1096, -0.9511, -0.2888}});
  EXPECT_LT((t.linear() - expected).cwiseAbs().maxCoeff(), 5e-5);
}

TEST(IcubFk, LeftArmV2Mirrors) {
  const auto& left = icub().chain("left_arm");
  const Transform t0 = left.tip(zeros(left));
  EXPECT_NEAR(t0.translation().x(), -0.01082, 5e-6);
  EXPECT_NEAR(t0.translation().y(), -0.08414, 5e-6);
  EXPECT_NEAR(t0.translation().z(), -0.18078, 5e-6);
  EXPECT_LT((t0.linear() - kPalmAtZero).cwiseAbs().maxCoeff(),
            1e-12);  // docs/design.md "iCub facts": "same"
  const Vec3 home = left.tip(degrees({0, 0, 0, -30, 30, 0, 45, 0, 0, 0})).translation();
  EXPECT_NEAR(home.x(), -0.30433, 5e-6);
  EXPECT_NEAR(home.y(), -0.20234, 5e-6);
  EXPECT_NEAR(home.z(), 0.02591, 5e-6);

  // The same arm joints (torso pitch free, roll and yaw 0) give mirror-image palm positions,
  // across the robot's sagittal plane y = 0.
  const auto& right = icub().chain("right_arm");
  Rng rng(41);
  for (int k = 0; k < 200; ++k) {
    JointVector q(10);
    for (int j = 0; j < 10; ++j) q[j] = rng.uniform(right.lower()[j], right.upper()[j]);
    q[1] = q[2] = 0.0;
    const Vec3 pr = right.tip(q).translation(), pl = left.tip(q).translation();
    EXPECT_NEAR(pl.x(), pr.x(), 1e-12);
    EXPECT_NEAR(pl.y(), -pr.y(), 1e-12);
    EXPECT_NEAR(pl.z(), pr.z(), 1e-12);
  }
}

TEST(IcubFk, V1Variant) {
  const auto& c = icub().chain("right_arm_v1");
  const Transform t = c.tip(zeros(c));
  EXPECT_NEAR(t.translation().x(), -0.01082, 5e-6);
  EXPECT_NEAR(t.translation().y(), 0.09412, 5e-6);
  EXPECT_NEAR(t.translation().z(), -0.17678, 5e-6);
  EXPECT_LT((t.linear() - kPalmAtZero).cwiseAbs().maxCoeff(), 1e-12);
  const Vec3 l = icub().chain("left_arm_v1").tip(zeros(c)).translation();
  EXPECT_NEAR(l.y(), -0.09412, 5e-6);
}

TEST(IcubFk, EyeCentresAndCameraFrameAtZero) {
  // Camera R at q = 0: x_cam -> robot right, y_cam -> down, z_cam (optical axis) -> forward.
  const Mat3 cam = rows({{0, 0, -1}, {1, 0, 0}, {0, -1, 0}});
  struct Case {
    const char* chain;
    double x, y, z;
  };
  for (const Case& c :
       {Case{"right_eye", -0.0564, 0.034, 0.34685}, Case{"left_eye", -0.0564, -0.034, 0.34685},
        Case{"right_eye_v1", -0.06281, 0.034, 0.3408},
        Case{"left_eye_v1", -0.06281, -0.034, 0.3408}}) {
    SCOPED_TRACE(c.chain);
    const auto& chain = icub().chain(c.chain);
    ASSERT_EQ(chain.num_joints(), 9);
    const Transform t = chain.tip(zeros(chain));
    EXPECT_NEAR(t.translation().x(), c.x, 5e-6);
    EXPECT_NEAR(t.translation().y(), c.y, 5e-6);
    EXPECT_NEAR(t.translation().z(), c.z, 5e-6);
    EXPECT_LT((t.linear() - cam).cwiseAbs().maxCoeff(), 1e-12);
  }
  // 68 mm baseline.
  const Vec3 l = icub().chain("left_eye").tip(zeros(icub().chain("left_eye"))).translation();
  const Vec3 r = icub().chain("right_eye").tip(zeros(icub().chain("right_eye"))).translation();
  EXPECT_NEAR((l - r).norm(), 0.068, 1e-12);
}

TEST(IcubFk, VersionVergenceMapping) {
  const auto& left = icub().chain("left_eye");
  const auto& right = icub().chain("right_eye");
  const JointVector q = degrees({5, -3, 10, -10, 4, 12, -8, 7, 16});
  // pan: left = version + vergence/2, right = version - vergence/2 (link 7).
  EXPECT_NEAR(left.link_angles(q)[7], (7 + 8) * kDeg, 1e-12);
  EXPECT_NEAR(right.link_angles(q)[7], (7 - 8) * kDeg, 1e-12);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(left.link_angles(q)[i], q[i]);

  // Positive vergence converges: the optical axes (camera z) meet in front of the head at
  // baseline / (2 tan(vergence / 2)) from the eyes' midpoint, on the gaze direction.
  for (double vergence : {4.0, 10.0, 30.0}) {
    const JointVector g = degrees({0, 0, 0, 0, 0, 0, 0, 0, vergence});
    const Transform tl = left.tip(g), tr = right.tip(g);
    const Vec3 pl = tl.translation(), pr = tr.translation();
    const Vec3 dl = tl.linear().col(2), dr = tr.linear().col(2);
    // Closest points of the two rays.
    const Vec3 w = pl - pr;
    const double b = dl.dot(dr), d = dl.dot(w), e = dr.dot(w);
    const double sl = (b * e - d) / (1 - b * b), sr = (e - b * d) / (1 - b * b);
    const Vec3 xl = pl + sl * dl, xr = pr + sr * dr;
    EXPECT_LT((xl - xr).norm(), 1e-9);  // they intersect
    EXPECT_GT(sl, 0);
    const double expected = 0.034 / std::tan(0.5 * vergence * kDeg);
    EXPECT_NEAR((xl - 0.5 * (pl + pr)).norm(), expected, 1e-9);
    EXPECT_LT(xl.x(), -0.05);        // in front (x < 0)
    EXPECT_NEAR(xl.y(), 0.0, 1e-9);  // on the midline when version = 0
  }
  // Vergence 0: parallel axes whatever the version.
  const JointVector par = degrees({0, 0, 0, 0, 0, 0, 0, 23, 0});
  EXPECT_LT((left.tip(par).linear().col(2) - right.tip(par).linear().col(2)).norm(), 1e-12);
  // The pan link limits [-50, 50] bound version + vergence/2 as a linear constraint.
  EXPECT_TRUE(left.is_feasible(degrees({0, 0, 0, 0, 0, 0, 0, 40, 20})));
  EXPECT_FALSE(left.is_feasible(degrees({0, 0, 0, 0, 0, 0, 0, 45, 20})));
  EXPECT_TRUE(right.is_feasible(degrees({0, 0, 0, 0, 0, 0, 0, 45, 20})));
}

// Independent reference: H0 · Π Rz(θ) Tz(d) Tx(a) Rx(α) · HN with 4x4 matrices.
Transform naive_fk(const KinematicChain& c, const JointVector& q, int upto) {
  Eigen::Matrix4d t = c.base().matrix();
  const JointVector ql = c.link_angles(q);
  for (int i = 0; i < upto; ++i) {
    const DhLink& l = c.links()[i];
    Eigen::Matrix4d rz = Eigen::Matrix4d::Identity(), tz = rz, tx = rz, rx = rz;
    rz.topLeftCorner<3, 3>() = Eigen::AngleAxisd(ql[i] + l.offset, Vec3::UnitZ()).matrix();
    tz(2, 3) = l.d;
    tx(0, 3) = l.a;
    rx.topLeftCorner<3, 3>() = Eigen::AngleAxisd(l.alpha, Vec3::UnitX()).matrix();
    t = t * rz * tz * tx * rx;
  }
  Transform out;
  out.matrix() = t;
  return out;
}

std::vector<const KinematicChain*> all_chains() {
  std::vector<const KinematicChain*> v;
  for (const auto& name : icub().chain_names()) v.push_back(&icub().chain(name));
  return v;
}

JointVector random_joints(const KinematicChain& c, Rng& rng) {
  JointVector q(c.num_joints());
  for (int j = 0; j < c.num_joints(); ++j) q[j] = rng.uniform(c.lower()[j], c.upper()[j]);
  return q;
}

TEST(ChainFk, FramesMatchPlainDhProduct) {
  Rng rng(7);
  const auto chains = all_chains();
  ASSERT_EQ(chains.size(), 8u + 10u);  // 4 arm + 4 eye chains, 2 hands x 5 fingers
  for (const KinematicChain* c : chains) {
    SCOPED_TRACE(c->name());
    for (int k = 0; k < 50; ++k) {
      const JointVector q = random_joints(*c, rng);
      const FrameList f = c->frames(q);
      ASSERT_EQ(static_cast<int>(f.size()), c->num_links() + 2);
      for (int i = 0; i <= c->num_links(); ++i)
        EXPECT_LT((f[i].matrix() - naive_fk(*c, q, i).matrix()).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((f.back().matrix() - c->tip(q).matrix()).cwiseAbs().maxCoeff(), 1e-15);
      // The reach bound holds.
      EXPECT_LE((c->tip(q).translation() - c->reach_center()).norm(), c->max_reach() + 1e-12);
    }
  }
}

TEST(ChainFk, JacobianEqualsFiniteDifferences) {
  Rng rng(11);
  const double h = 1e-6;
  for (const KinematicChain* c : all_chains()) {
    SCOPED_TRACE(c->name());
    for (int k = 0; k < 30; ++k) {
      const JointVector q = random_joints(*c, rng);
      Jacobian jac;
      const Transform t = c->tip_and_jacobian(q, jac);
      EXPECT_LT((t.matrix() - c->tip(q).matrix()).cwiseAbs().maxCoeff(), 1e-15);
      ASSERT_EQ(jac.cols(), c->num_joints());
      for (int j = 0; j < c->num_joints(); ++j) {
        JointVector qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        const Transform tp = c->tip(qp), tm = c->tip(qm);
        const Vec3 dv = (tp.translation() - tm.translation()) / (2 * h);
        // Angular velocity from R(q+h) R(q-h)ᵀ = exp(2h [ω]x).
        const Vec3 dw = log_so3(Quat(tp.linear() * tm.linear().transpose())) / (2 * h);
        EXPECT_LT((jac.col(j).head<3>() - dv).cwiseAbs().maxCoeff(), 1e-6) << "joint " << j;
        EXPECT_LT((jac.col(j).tail<3>() - dw).cwiseAbs().maxCoeff(), 1e-6) << "joint " << j;
      }
    }
  }
}

TEST(ChainFk, LimitsClampAndConstraints) {
  const auto& c = icub().chain("right_arm");
  EXPECT_EQ(c.num_joints(), 10);
  EXPECT_NEAR(c.lower()[3], -95.5 * kDeg, 1e-15);
  EXPECT_NEAR(c.upper()[4], 160.8 * kDeg, 1e-15);
  const JointVector mid = c.middle();
  EXPECT_TRUE(c.is_feasible(mid));
  JointVector out = mid;
  out[6] = 120 * kDeg;  // elbow max 106
  EXPECT_NEAR(c.joint_limit_violation(out), 14 * kDeg, 1e-12);
  EXPECT_EQ(c.clamp(out)[6], c.upper()[6]);
  // The extra iCub constraints come from the file: 7 rows, named.
  ASSERT_EQ(c.extra_constraints().size(), 7u);
  EXPECT_EQ(c.extra_constraints()[4].name, "max_abduction");
  JointVector abducted = mid;
  abducted[4] = 110 * kDeg;  // inside the box (160.8) but beyond the 100 deg max abduction
  EXPECT_EQ(c.joint_limit_violation(abducted), 0.0);
  EXPECT_NEAR(c.constraint_violation(abducted), 10 * kDeg, 1e-12);
  // Forearm band: at elbow 100 deg, prosup + 2.5 elbow <= 302.5 caps prosup at 52.5 - the box
  // (50) wins; at elbow 106 it caps prosup at 37.5.
  JointVector bent = mid;
  bent[6] = 106 * kDeg;
  bent[7] = 40 * kDeg;
  EXPECT_NEAR(c.constraint_violation(bent), 2.5 * kDeg, 1e-12);
  // Torso clearance: roll + (5/117) yaw >= 3091/117 deg.
  JointVector tucked = mid;
  tucked[4] = 20 * kDeg;
  tucked[5] = 0;
  EXPECT_NEAR(c.constraint_violation(tucked), (3091.0 / 117 - 20) * kDeg, 1e-12);
}

TEST(ChainFk, ArmCollisionShapesFollowTheirLinks) {
  const auto& c = icub().chain("right_arm");
  ASSERT_EQ(c.collision().size(), 5u);
  Rng rng(5);
  for (int k = 0; k < 20; ++k) {
    const FrameList f = c.frames(random_joints(c, rng));
    for (const auto& s : c.collision()) {
      const auto* cap = std::get_if<Capsule>(&s.geometry);
      ASSERT_NE(cap, nullptr);
      if (s.name == "upper_arm" || s.name == "forearm") {
        // link_capsule: from the previous frame's origin to this frame's origin.
        EXPECT_LT((f[s.frame] * cap->a - f[s.frame - 1].translation()).norm(), 1e-12);
        EXPECT_LT((f[s.frame] * cap->b - f[s.frame].translation()).norm(), 1e-12);
      }
    }
  }
  // zero_pose shapes are where the file says when every joint is 0.
  const FrameList f0 = c.frames(zeros(c));
  for (const auto& s : c.collision())
    if (s.name == "shoulder") {
      const auto& cap = std::get<Capsule>(s.geometry);
      EXPECT_LT((f0[s.frame] * cap.a - Vec3(-0.01082, 0.11012, 0.1753)).norm(), 1e-12);
      EXPECT_DOUBLE_EQ(cap.radius, 0.04);
      // ... and the shoulder centre is the shoulder-pitch frame's origin to 0.01 mm.
      EXPECT_LT((f0[s.frame].translation() - Vec3(-0.01082, 0.11012, 0.1753)).norm(), 1e-5);
    }
}

}  // namespace
}  // namespace ugrasp::robot
