// Force closure and the Ferrari-Canny ε (include/ugrasp/grasp/force_closure.hpp): polytopes with
// known ε and volume, a brute-force facet enumeration as the oracle for contact grasps, the
// classic closure cases (two point contacts, one face, soft fingers, small μ), invariances, the
// screen against Qhull alone, silence on degenerate input and bit-identity across threads.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "ugrasp/core/error.hpp"
#include "ugrasp/core/random.hpp"
#include "ugrasp/grasp/force_closure.hpp"

namespace {

using namespace ugrasp;
using namespace ugrasp::grasp;

// Box of half sides (a, b, c) about the origin; λ its bounding radius.
constexpr double kA = 0.03, kB = 0.04, kC = 0.05;
const double kLambda = std::sqrt(kA * kA + kB * kB + kC * kC);

// Thumb on the −x face, two fingers on the +x face. No lever arm along its normal, so every
// cone is oriented by its lever arm (the rigid-motion invariance below is then exact).
std::vector<ContactPoint> box_three_finger() {
  return {{Vec3(-kA, 0.0, 0.01), Vec3(-1, 0, 0)},
          {Vec3(kA, 0.02, 0.01), Vec3(1, 0, 0)},
          {Vec3(kA, -0.02, 0.01), Vec3(1, 0, 0)}};
}

// Four contacts at the vertices of a regular tetrahedron on a sphere of radius 4 cm.
std::vector<ContactPoint> sphere_tetrahedron() {
  const double r = 0.04;
  std::vector<ContactPoint> c;
  for (const Vec3& v : {Vec3(1, 1, 1), Vec3(1, -1, -1), Vec3(-1, 1, -1), Vec3(-1, -1, 1)}) {
    const Vec3 n = v.normalized();
    c.push_back({r * n, n});
  }
  return c;
}

// The oracle: every hyperplane a·x = 1 through 6 of the points with all points on the side of
// 0 supports a facet at distance 1/|a|; with 0 inside, ε is the least of these distances.
// Independent of Qhull; O(C(n, 6)) 6×6 solves.
double brute_force_epsilon(const std::vector<Vec6>& w) {
  const int n = static_cast<int>(w.size());
  double best = -1.0;  // max |a|
  std::array<int, 6> idx{0, 1, 2, 3, 4, 5};
  while (true) {
    Mat6 a_rows;
    for (int r = 0; r < 6; ++r) a_rows.row(r) = w[static_cast<std::size_t>(idx[r])].transpose();
    const Eigen::PartialPivLU<Mat6> lu(a_rows);
    if (std::abs(lu.determinant()) > 1e-12) {
      const Vec6 a = lu.solve(Vec6::Ones());
      bool supporting = true;
      for (const Vec6& x : w)
        if (a.dot(x) > 1.0 + 1e-9) {
          supporting = false;
          break;
        }
      if (supporting) best = std::max(best, a.norm());
    }
    int k = 5;  // next 6-subset in lexicographic order
    while (k >= 0 && idx[k] == n - 6 + k) --k;
    if (k < 0) break;
    ++idx[k];
    for (int j = k + 1; j < 6; ++j) idx[j] = idx[j - 1] + 1;
  }
  return best > 0.0 ? 1.0 / best : 0.0;
}

std::vector<ContactPoint> moved(const std::vector<ContactPoint>& c, const Pose& pose) {
  std::vector<ContactPoint> out;
  for (const ContactPoint& p : c) out.push_back({pose * p.point, pose.rotation * p.normal});
  return out;
}

// Random contacts on the box surface with normals tilted by up to `tilt` radians.
std::vector<ContactPoint> random_box_contacts(Rng& rng, int count, double tilt) {
  const std::array<double, 3> half{kA, kB, kC};
  std::vector<ContactPoint> c;
  for (int i = 0; i < count; ++i) {
    const int face = static_cast<int>(rng.uniform() * 6.0);
    const int axis = face / 2;
    const double sign = face % 2 == 0 ? 1.0 : -1.0;
    Vec3 p, n = Vec3::Zero();
    for (int k = 0; k < 3; ++k) p[k] = rng.uniform(-half[k], half[k]);
    p[axis] = sign * half[axis];
    n[axis] = sign;
    if (tilt > 0.0) {
      const Vec3 axis_dir = n.cross(rng.unit_vector()).normalized();
      n = Eigen::AngleAxisd(rng.uniform(0.0, tilt), axis_dir) * n;
    }
    c.push_back({p, n});
  }
  return c;
}

bool same_bits(const ForceClosureResult& a, const ForceClosureResult& b) {
  return a.force_closure == b.force_closure && a.degenerate == b.degenerate &&
         a.wrenches == b.wrenches && std::memcmp(&a.epsilon, &b.epsilon, sizeof(double)) == 0 &&
         std::memcmp(&a.volume, &b.volume, sizeof(double)) == 0;
}

Vec6 unit(int k, double s = 1.0) {
  Vec6 e = Vec6::Zero();
  e[k] = s;
  return e;
}

TEST(ForceClosure, WrenchesFollowTheConeFormula) {
  const ContactPoint contact{Vec3(0.01, 0.02, 0.03), Vec3(0.0, 0.0, 2.0)};  // not unit length
  const Vec3 centre(0.005, -0.01, 0.0);
  FrictionModel model;
  model.mu = 0.4;
  model.cone_edges = 6;
  const double lambda = 0.07;
  const auto w = grasp_wrenches(std::span(&contact, 1), centre, lambda, model);
  ASSERT_EQ(w.size(), 6u);
  const Vec3 n(0, 0, -1), r = contact.point - centre;
  for (std::size_t j = 0; j < w.size(); ++j) {
    const Vec3 f = w[j].head<3>();
    EXPECT_NEAR(f.dot(n), 1.0, 1e-15);             // unit normal component
    EXPECT_NEAR((f - n).norm(), model.mu, 1e-15);  // tangential reach μ
    EXPECT_NEAR((w[j].tail<3>() - r.cross(f) / lambda).norm(), 0.0, 1e-15);
    // consecutive edges 60° apart around the normal, counter-clockwise about n
    const Vec3 t0 = f - n, t1 = w[(j + 1) % w.size()].head<3>() - n;
    EXPECT_NEAR(std::atan2(t0.cross(t1).dot(n), t0.dot(t1)), kPi / 3.0, 1e-12);
  }
  // t1 points along the lever arm's part orthogonal to n.
  const Vec3 lever = (r - r.dot(n) * n).normalized();
  EXPECT_NEAR(((w[0].head<3>() - n) / model.mu - lever).norm(), 0.0, 1e-12);

  model.soft_finger = true;
  model.torsion_ratio = 0.1;
  const auto ws = grasp_wrenches(std::span(&contact, 1), centre, lambda, model);
  ASSERT_EQ(ws.size(), 8u);
  for (int k = 0; k < 2; ++k) {
    const Vec6& x = ws[6 + static_cast<std::size_t>(k)];
    EXPECT_NEAR((x.head<3>() - n).norm(), 0.0, 1e-15);
    const Vec3 expected = r.cross(n) / lambda + (k == 0 ? 0.1 : -0.1) * n;
    EXPECT_NEAR((x.tail<3>() - expected).norm(), 0.0, 1e-15);
  }
}

TEST(ForceClosure, PolytopesWithKnownEpsilonAndVolume) {
  // Cross-polytope ±e_k: facets x·(±1,...)/√6 = 1/√6, volume 2^6/6!.
  std::vector<Vec6> cross;
  for (int k = 0; k < 6; ++k) {
    cross.push_back(unit(k));
    cross.push_back(unit(k, -1.0));
  }
  auto r = evaluate_wrench_hull(cross);
  EXPECT_TRUE(r.force_closure);
  EXPECT_FALSE(r.degenerate);
  EXPECT_EQ(r.wrenches, 12);
  EXPECT_NEAR(r.epsilon, 1.0 / std::sqrt(6.0), 1e-12);
  EXPECT_NEAR(r.volume, 64.0 / 720.0, 1e-12);

  // Cube [−1, 1]^6: ε = 1, volume 64; shifted by 0.3 e_0: ε = 0.7 (mutation of the input).
  std::vector<Vec6> cube, shifted;
  for (int bits = 0; bits < 64; ++bits) {
    Vec6 v;
    for (int k = 0; k < 6; ++k) v[k] = (bits >> k) & 1 ? 1.0 : -1.0;
    cube.push_back(v);
    shifted.push_back(v + unit(0, 0.3));
  }
  r = evaluate_wrench_hull(cube);
  EXPECT_TRUE(r.force_closure);
  EXPECT_NEAR(r.epsilon, 1.0, 1e-12);
  EXPECT_NEAR(r.volume, 64.0, 1e-9);
  r = evaluate_wrench_hull(shifted);
  EXPECT_TRUE(r.force_closure);
  EXPECT_NEAR(r.epsilon, 0.7, 1e-12);
  EXPECT_NEAR(r.volume, 64.0, 1e-9);

  // Simplex e_0..e_5 and −a·1 (a = 0.1): the facet opposite e_k is b·x = 1 with b_i = 1 (i ≠ k),
  // b_k = −1/a − 5 = −15, distance 1/√230; the facet opposite −a·1 is at 1/√6. Volume
  // det(I + a·11ᵀ)/6! = (1 + 6a)/720.
  std::vector<Vec6> simplex;
  for (int k = 0; k < 6; ++k) simplex.push_back(unit(k));
  simplex.push_back(Vec6::Constant(-0.1));
  r = evaluate_wrench_hull(simplex);
  EXPECT_TRUE(r.force_closure);
  EXPECT_NEAR(r.epsilon, 1.0 / std::sqrt(230.0), 1e-12);
  EXPECT_NEAR(r.volume, 1.6 / 720.0, 1e-12);
  EXPECT_NEAR(brute_force_epsilon(simplex), 1.0 / std::sqrt(230.0), 1e-12);  // the oracle too

  // With +a·1 instead, 0 is outside: not force closure, yet a full hull.
  simplex.back() = Vec6::Constant(0.1);
  r = evaluate_wrench_hull(simplex);
  EXPECT_FALSE(r.force_closure);
  EXPECT_FALSE(r.degenerate);
  EXPECT_EQ(r.epsilon, 0.0);
  EXPECT_EQ(r.volume, 0.0);
  EXPECT_TRUE(separable_from_origin(simplex));

  EXPECT_FALSE(in_force_closure(simplex));
  // 0 on a facet (the cube shifted by exactly 1): ε = 0, not closure by either route.
  for (auto& v : shifted) v += unit(0, 0.7);
  EXPECT_FALSE(evaluate_wrench_hull(shifted).force_closure);
  EXPECT_FALSE(in_force_closure(shifted));

  // Six points: no 6-D interior.
  simplex.pop_back();
  r = evaluate_wrench_hull(simplex);
  EXPECT_TRUE(r.degenerate);
  EXPECT_FALSE(r.force_closure);
  EXPECT_FALSE(in_force_closure(simplex));
  EXPECT_TRUE(in_force_closure(cross));
  EXPECT_TRUE(in_force_closure(cube));
}

TEST(ForceClosure, BoxThreeFingerGraspMatchesTheOracle) {
  const auto contacts = box_three_finger();
  const auto r = evaluate_force_closure(contacts, Vec3::Zero(), kLambda);
  EXPECT_TRUE(r.force_closure);
  EXPECT_FALSE(r.degenerate);
  EXPECT_EQ(r.wrenches, 24);
  const double oracle = brute_force_epsilon(grasp_wrenches(contacts, Vec3::Zero(), kLambda));
  EXPECT_GT(oracle, 0.01);
  EXPECT_NEAR(r.epsilon, oracle, 1e-10);
  EXPECT_GT(r.volume, 0.0);
  // Mutation: the same grasp at μ = 0.45 is off the μ = 0.5 oracle by far more than the tolerance.
  FrictionModel lower;
  lower.mu = 0.45;
  EXPECT_GT(
      std::abs(evaluate_force_closure(contacts, Vec3::Zero(), kLambda, lower).epsilon - oracle),
      1e-4);
}

TEST(ForceClosure, SphereTetrahedronMatchesTheOracle) {
  const auto contacts = sphere_tetrahedron();
  FrictionModel model;
  model.cone_edges = 6;  // 24 wrenches keep the oracle at C(24, 6) subsets
  const double lambda = 0.04;
  const auto r = evaluate_force_closure(contacts, Vec3::Zero(), lambda, model);
  EXPECT_TRUE(r.force_closure);
  const double oracle = brute_force_epsilon(grasp_wrenches(contacts, Vec3::Zero(), lambda, model));
  EXPECT_GT(oracle, 0.01);
  EXPECT_NEAR(r.epsilon, oracle, 1e-10);
  // Friction alone resists torque here (every lever arm is along its normal): with a tenth of
  // the friction, torque resistance and ε shrink about tenfold.
  model.mu = 0.05;
  const auto small = evaluate_force_closure(contacts, Vec3::Zero(), lambda, model);
  EXPECT_TRUE(small.force_closure);
  EXPECT_LT(small.epsilon, 0.2 * r.epsilon);
}

TEST(ForceClosure, InvariantUnderRigidMotionScaleAndOrder) {
  const auto contacts = box_three_finger();
  const auto base = evaluate_force_closure(contacts, Vec3::Zero(), kLambda);
  ASSERT_TRUE(base.force_closure);
  Rng rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const Pose pose(rng.rotation(), rng.in_ball(0.5));
    const auto r = evaluate_force_closure(moved(contacts, pose), pose.translation, kLambda);
    EXPECT_TRUE(r.force_closure);
    EXPECT_NEAR(r.epsilon, base.epsilon, 1e-10 * base.epsilon);
    EXPECT_NEAR(r.volume, base.volume, 1e-8 * base.volume);
    // Mutation: the contacts moved but the torque origin left behind gives another ε.
    const auto wrong = evaluate_force_closure(moved(contacts, pose), Vec3::Zero(), kLambda);
    EXPECT_GT(std::abs(wrong.epsilon - base.epsilon), 1e-3 * base.epsilon);
  }
  // Scaling the lever arms and λ together leaves the wrenches unchanged.
  std::vector<ContactPoint> scaled = contacts;
  for (auto& c : scaled) c.point *= 3.0;
  const auto s = evaluate_force_closure(scaled, Vec3::Zero(), 3.0 * kLambda);
  EXPECT_NEAR(s.epsilon, base.epsilon, 1e-12);
  // λ alone scales torques only: a larger λ shrinks the torque part and with it ε here.
  const auto big = evaluate_force_closure(contacts, Vec3::Zero(), 3.0 * kLambda);
  EXPECT_LT(big.epsilon, base.epsilon - 1e-3);
  // Contact order does not matter.
  std::vector<ContactPoint> reordered{contacts[2], contacts[0], contacts[1]};
  EXPECT_NEAR(evaluate_force_closure(reordered, Vec3::Zero(), kLambda).epsilon, base.epsilon,
              1e-12);
}

TEST(ForceClosure, TwoPointContactsAreNeverForceClosure) {
  // Antipodal through the centre and off it: no torsion about the contact line (rank 5).
  for (const double y : {0.0, 0.013}) {
    const std::vector<ContactPoint> pair{{Vec3(-kA, y, 0.02), Vec3(-1, 0, 0)},
                                         {Vec3(kA, y, 0.02), Vec3(1, 0, 0)}};
    const auto r = evaluate_force_closure(pair, Vec3::Zero(), kLambda);
    EXPECT_FALSE(r.force_closure);
    EXPECT_TRUE(r.degenerate);
    EXPECT_EQ(r.epsilon, 0.0);
    EXPECT_EQ(r.wrenches, 16);
  }
}

TEST(ForceClosure, ContactsOnOneSideAreNotForceClosure) {
  // Four contacts on the top face: every wrench has n·f = 1, a flat hull.
  const std::vector<ContactPoint> top{{Vec3(0.01, 0.01, kC), Vec3(0, 0, 1)},
                                      {Vec3(-0.01, 0.02, kC), Vec3(0, 0, 1)},
                                      {Vec3(0.02, -0.03, kC), Vec3(0, 0, 1)},
                                      {Vec3(-0.02, -0.01, kC), Vec3(0, 0, 1)}};
  auto r = evaluate_force_closure(top, Vec3::Zero(), kLambda);
  EXPECT_FALSE(r.force_closure);
  EXPECT_TRUE(r.degenerate);
  EXPECT_EQ(r.epsilon, 0.0);
  // Top and +x faces: everything pushes towards −x and −z. A full hull with 0 outside it, which
  // both the screen and Qhull alone see.
  std::vector<ContactPoint> corner = top;
  corner.push_back({Vec3(kA, 0.0, 0.0), Vec3(1, 0, 0)});
  corner.push_back({Vec3(kA, 0.03, -0.04), Vec3(1, 0, 0)});
  const auto w = grasp_wrenches(corner, Vec3::Zero(), kLambda);
  EXPECT_TRUE(separable_from_origin(w));
  const auto hull = evaluate_wrench_hull(w);
  EXPECT_FALSE(hull.degenerate);
  EXPECT_FALSE(hull.force_closure);
  r = evaluate_force_closure(corner, Vec3::Zero(), kLambda);
  EXPECT_TRUE(same_bits(r, hull));
  EXPECT_FALSE(separable_from_origin(grasp_wrenches(box_three_finger(), Vec3::Zero(), kLambda)));
}

TEST(ForceClosure, SoftFingersCloseAnAntipodalPair) {
  // The squeezing pair resists every force and every torque but the one about the contact line
  // (friction at both contacts); torsional friction supplies that one.
  const std::vector<ContactPoint> pair{{Vec3(-kA, 0.0, 0.0), Vec3(-1, 0, 0)},
                                       {Vec3(kA, 0.0, 0.0), Vec3(1, 0, 0)}};
  FrictionModel soft;
  soft.soft_finger = true;
  const auto r = evaluate_force_closure(pair, Vec3::Zero(), kLambda, soft);
  EXPECT_TRUE(r.force_closure);
  EXPECT_EQ(r.wrenches, 20);
  // Torque about x (u = e_3) reaches at most γ: ε ≤ γ, and here the torsion is the bottleneck.
  EXPECT_LE(r.epsilon, soft.torsion_ratio + 1e-12);
  EXPECT_GT(r.epsilon, 0.5 * soft.torsion_ratio);
  EXPECT_NEAR(r.epsilon, brute_force_epsilon(grasp_wrenches(pair, Vec3::Zero(), kLambda, soft)),
              1e-10);
  FrictionModel weaker = soft;
  weaker.torsion_ratio = 0.01;
  const auto w = evaluate_force_closure(pair, Vec3::Zero(), kLambda, weaker);
  EXPECT_TRUE(w.force_closure);
  EXPECT_LE(w.epsilon, 0.01 + 1e-12);
  EXPECT_LT(w.epsilon, r.epsilon);
  // Nguyen's condition: the contact line must lie inside both cones (atan 0.5 = 26.6°).
  for (const double tilt_deg : {10.0, 35.0}) {
    const double t = tilt_deg * kPi / 180.0;
    const std::vector<ContactPoint> tilted{
        {Vec3(-kA, 0.0, 0.0), Vec3(-std::cos(t), std::sin(t), 0)},
        {Vec3(kA, 0.0, 0.0), Vec3(std::cos(t), std::sin(t), 0)}};
    EXPECT_EQ(evaluate_force_closure(tilted, Vec3::Zero(), kLambda, soft).force_closure,
              tilt_deg < 26.0)
        << tilt_deg;
  }
}

TEST(ForceClosure, EpsilonGrowsWithFriction) {
  const auto contacts = box_three_finger();
  double previous = 0.0;
  for (const double mu : {0.05, 0.1, 0.2, 0.5, 1.0}) {
    FrictionModel model;
    model.mu = mu;
    const auto r = evaluate_force_closure(contacts, Vec3::Zero(), kLambda, model);
    EXPECT_TRUE(r.force_closure) << mu;
    EXPECT_GT(r.epsilon, previous * (1.0 + 1e-6)) << mu;
    // A tangential force along y is friction alone: ε ≤ μ.
    EXPECT_LE(r.epsilon, mu) << mu;
    previous = r.epsilon;
  }
}

TEST(ForceClosure, DegenerateInputIsQuietAndNotForceClosure) {
  const ContactPoint c{Vec3(kA, 0.0, 0.0), Vec3(1, 0, 0)};
  const std::vector<ContactPoint> same{c, c, c};
  testing::internal::CaptureStderr();
  ForceClosureResult r;
  EXPECT_NO_THROW(r = evaluate_force_closure(same, Vec3::Zero(), kLambda));
  // Near-flat and clustered wrench sets straight to Qhull.
  Rng rng(3);
  int full = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const double noise = std::pow(10.0, -1.0 - trial % 8);  // 1e-1 .. 1e-8
    std::vector<Vec6> w;
    for (int i = 0; i < 20; ++i) {
      Vec6 x;
      for (int k = 0; k < 5; ++k) x[k] = rng.uniform(-1.0, 1.0);
      x[5] = noise * rng.uniform(-1.0, 1.0);
      w.push_back(x);
      w.push_back(x);  // duplicates
    }
    const auto h = evaluate_wrench_hull(w);
    if (!h.degenerate) ++full;
    // A slab |x_5| ≤ noise holds no ball wider than noise.
    EXPECT_LE(h.epsilon, noise);
    EXPECT_TRUE(same_bits(h, evaluate_wrench_hull(w)));
  }
  const std::vector<Vec6> bad{Vec6::Constant(std::nan("")),
                              unit(0),
                              unit(1),
                              unit(2),
                              unit(3),
                              unit(4),
                              unit(5),
                              unit(0, -1)};
  const auto nan_result = evaluate_wrench_hull(bad);
  const std::string printed = testing::internal::GetCapturedStderr();
  EXPECT_EQ(printed, "");
  EXPECT_TRUE(r.degenerate);
  EXPECT_FALSE(r.force_closure);
  EXPECT_EQ(r.epsilon, 0.0);
  EXPECT_EQ(r.volume, 0.0);
  EXPECT_EQ(r.wrenches, 24);
  EXPECT_GT(full, 10);  // Qhull did run on many of them
  EXPECT_LT(full, 60);  // and the thinnest were called flat
  EXPECT_TRUE(nan_result.degenerate);
  const auto none = evaluate_force_closure(std::span<const ContactPoint>(), Vec3::Zero(), kLambda);
  EXPECT_TRUE(none.degenerate);
  EXPECT_EQ(none.wrenches, 0);
}

TEST(ForceClosure, ScreensAndVerdictAgreeWithQhullAloneAndWithTheOracle) {
  Rng rng(20240611);
  int closures = 0, screened = 0, open = 0, degenerate = 0, oracle_checks = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int count = 2 + trial % 4;
    const auto contacts = random_box_contacts(rng, count, trial % 2 == 0 ? 0.0 : 0.3);
    FrictionModel model;
    model.mu = rng.uniform(0.2, 1.0);
    model.soft_finger = trial % 5 == 0;
    const Vec3 centre = rng.in_ball(0.01);
    const auto w = grasp_wrenches(contacts, centre, kLambda, model);
    const auto full = evaluate_force_closure(contacts, centre, kLambda, model);
    const auto hull = evaluate_wrench_hull(w);
    ASSERT_TRUE(same_bits(full, hull)) << trial;
    if (full.force_closure) ++closures;
    if (full.degenerate) ++degenerate;
    if (!full.force_closure && !full.degenerate) ++open;
    EXPECT_EQ(in_force_closure(contacts, centre, kLambda, model), full.force_closure) << trial;
    if (!full.degenerate && separable_from_origin(w)) {
      ++screened;
      EXPECT_FALSE(hull.force_closure) << trial;
    }
    if (full.force_closure && w.size() <= 24 && oracle_checks < 25) {
      ++oracle_checks;
      EXPECT_NEAR(full.epsilon, brute_force_epsilon(w), 1e-9) << trial;
    }
  }
  EXPECT_GT(closures, 20);
  EXPECT_GT(screened, 20);
  EXPECT_GT(degenerate, 20);
  EXPECT_GE(open, screened);
  EXPECT_GE(oracle_checks, 10);
}

TEST(ForceClosure, BitIdenticalAcrossThreads) {
  Rng rng(99);
  struct Case {
    std::vector<ContactPoint> contacts;
    FrictionModel model;
  };
  std::vector<Case> cases;
  for (int i = 0; i < 200; ++i) {
    Case c{random_box_contacts(rng, 3 + i % 3, 0.2), FrictionModel{}};
    c.model.soft_finger = i % 4 == 0;
    cases.push_back(c);
  }
  std::vector<ForceClosureResult> serial, parallel(cases.size());
  for (const Case& c : cases)
    serial.push_back(evaluate_force_closure(c.contacts, Vec3::Zero(), kLambda, c.model));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t i = static_cast<std::size_t>(t); i < cases.size(); i += 4)
        parallel[i] =
            evaluate_force_closure(cases[i].contacts, Vec3::Zero(), kLambda, cases[i].model);
    });
  for (auto& t : threads) t.join();
  int closures = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    EXPECT_TRUE(same_bits(serial[i], parallel[i])) << i;
    closures += serial[i].force_closure ? 1 : 0;
  }
  EXPECT_GT(closures, 20);
  EXPECT_LT(closures, 200);
}

TEST(ForceClosure, InvalidInputNamesTheField) {
  const auto contacts = box_three_finger();
  const auto message = [&](auto&& call) {
    try {
      call();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  };
  FrictionModel m;
  m.mu = 0.0;
  EXPECT_NE(message([&] {
              evaluate_force_closure(contacts, Vec3::Zero(), kLambda, m);
            }).find("friction model: mu"),
            std::string::npos);
  m = {};
  m.cone_edges = 2;
  EXPECT_NE(message([&] { validate(m); }).find("cone_edges"), std::string::npos);
  m = {};
  m.torsion_ratio = 0.0;
  EXPECT_NE(message([&] { validate(m); }).find("torsion_ratio"), std::string::npos);
  EXPECT_NE(
      message([&] { evaluate_force_closure(contacts, Vec3::Zero(), 0.0); }).find("torque_scale"),
      std::string::npos);
  auto bad = contacts;
  bad[1].normal = Vec3::Zero();
  EXPECT_NE(message([&] {
              evaluate_force_closure(bad, Vec3::Zero(), kLambda);
            }).find("contact 1: normal"),
            std::string::npos);
  bad = contacts;
  bad[2].point.x() = std::nan("");
  EXPECT_NE(
      message([&] { evaluate_force_closure(bad, Vec3::Zero(), kLambda); }).find("contact 2: point"),
      std::string::npos);
  EXPECT_EQ(message([&] { validate(FrictionModel{}); }), "no InputError");
}

}  // namespace
