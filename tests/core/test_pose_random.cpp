#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "ugrasp/core/parallel.hpp"
#include "ugrasp/core/pose.hpp"
#include "ugrasp/core/random.hpp"

using namespace ugrasp;

TEST(Pose, ExpLogRoundTrip) {
  Rng rng(7);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 w = rng.in_ball(kPi * 0.999);
    const Vec3 back = log_so3(exp_so3(w));
    EXPECT_LT((back - w).norm(), 1e-9) << w.transpose();
  }
}

TEST(Pose, ComposeInverseIsIdentity) {
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    const Pose p(rng.rotation(), rng.in_ball(1.0));
    const Pose id = p * p.inverse();
    EXPECT_LT(id.translation.norm(), 1e-12);
    EXPECT_LT(rotation_angle(id.rotation, Quat::Identity()), 1e-7);
    const Vec3 x = rng.in_ball(1.0);
    EXPECT_LT((p.inverse_apply(p * x) - x).norm(), 1e-12);
  }
}

TEST(Random, SameSeedSameStream) {
  Rng a(42), b(42);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next_u64(), b.next_u64());
  Rng c(42);
  EXPECT_NE(c.stream(1).next_u64(), c.stream(2).next_u64());
  EXPECT_EQ(c.stream(5).next_u64(), Rng(42).stream(5).next_u64());
}

TEST(Random, NormalMoments) {
  Rng rng(11);
  double s = 0, s2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal();
    s += x;
    s2 += x * x;
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.01);
}

TEST(Random, UniformRotationsHaveUniformAngleDistribution) {
  // For Haar-uniform rotations, the angle has density (1 - cos t) / pi on [0, pi]; its mean is
  // pi/2 + 2/pi.
  Rng rng(5);
  double mean = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) mean += rotation_angle(rng.rotation(), Quat::Identity());
  EXPECT_NEAR(mean / n, kPi / 2 + 2 / kPi, 0.01);
}

TEST(Parallel, EveryIndexOnceAnyThreadCount) {
  for (unsigned t : {1u, 2u, 3u, 8u}) {
    std::vector<std::atomic<int>> hits(1001);
    parallel_for(hits.size(), t, [&](std::size_t i) { hits[i]++; });
    for (auto& h : hits) EXPECT_EQ(h.load(), 1);
  }
}

TEST(Parallel, RethrowsTheSmallestFailingIndex) {
  for (unsigned t : {1u, 2u, 5u}) {
    try {
      parallel_for(1000, t, [](std::size_t i) {
        if (i % 100 == 37) throw std::runtime_error(std::to_string(i));
      });
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "37") << t << " threads";
    }
  }
}

TEST(Parallel, NestedAndConcurrentCallsFinish) {
  // A call from inside f runs serially; calls from two threads share the workers in turn.
  std::vector<std::atomic<int>> hits(64 * 64);
  auto nested = [&] {
    parallel_for(64, 2, [&](std::size_t i) {
      parallel_for(64, 2, [&](std::size_t j) { hits[i * 64 + j]++; });
    });
  };
  std::thread other(nested);
  nested();
  other.join();
  for (auto& h : hits) EXPECT_EQ(h.load(), 2);
}

TEST(Parallel, RethrowsWorkerException) {
  EXPECT_THROW(parallel_for(100, 4,
                            [](std::size_t i) {
                              if (i == 77) throw std::runtime_error("x");
                            }),
               std::runtime_error);
}
