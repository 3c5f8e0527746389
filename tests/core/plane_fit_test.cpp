#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <limits>
#include <random>

#include "planegrip/core/plane.hpp"
#include "support/random_shapes.hpp"

namespace planegrip {
namespace {

PointMoments SamplePlane(const Eigen::Vector3d& n, double d, int count, double noise,
                         unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::normal_distribution<double> gauss(0.0, noise);
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  PointMoments moments;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d p = -d * n + uniform(rng) * u + 0.5 * uniform(rng) * v + gauss(rng) * n;
    moments.Add(p);
  }
  return moments;
}

TEST(FitPlane, RecoversAnExactPlaneWithNormalTowardsTheViewpoint) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.5, 0.8).normalized();
  const PointMoments moments = SamplePlane(n, 1.5, 200, 0.0, 1);
  const PlaneFit dut = FitPlane(moments, Eigen::Vector3d::Zero());
  ASSERT_TRUE(dut.valid);
  EXPECT_NEAR(dut.plane.normal.dot(n), 1.0, 1e-12);
  EXPECT_NEAR(dut.plane.offset_m, 1.5, 1e-12);
  EXPECT_NEAR(dut.rms_m, 0.0, 1e-7);  // sqrt of a rounding-level eigenvalue
  // Seen from the other side, the normal flips and the offset stays the viewpoint's distance.
  const PlaneFit flipped = FitPlane(moments, -4.0 * n);
  EXPECT_NEAR(flipped.plane.normal.dot(n), -1.0, 1e-12);
  EXPECT_NEAR(flipped.plane.SignedDistance(-4.0 * n), 2.5, 1e-12);
}

TEST(FitPlane, ResidualAndCovarianceMatchTheNoise) {
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  const PointMoments moments = SamplePlane(n, 2.0, 20000, 0.003, 2);
  const PlaneFit dut = FitPlane(moments, Eigen::Vector3d::Zero());
  ASSERT_TRUE(dut.valid);
  EXPECT_NEAR(dut.rms_m, 0.003, 1e-4);
  // Predicted normal spread: sigma / sqrt(N * lambda) per in-plane axis.
  const double predicted = 0.003 / std::sqrt(20000 * (1.0 / 3.0));
  EXPECT_NEAR(std::sqrt(dut.covariance(0, 0) + dut.covariance(1, 1)),
              std::sqrt(predicted * predicted * (1.0 + 4.0)), 0.1 * predicted);
  EXPECT_NEAR(dut.covariance(2, 2), 0.0, 1e-12);  // no spread along the normal itself
}

TEST(FitPlane, RejectsTooFewAndCollinearPoints) {
  PointMoments two;
  two.Add({0, 0, 1});
  two.Add({1, 0, 1});
  EXPECT_FALSE(FitPlane(two, Eigen::Vector3d::Zero()).valid);
  PointMoments line;
  for (int i = 0; i < 10; ++i) line.Add(Eigen::Vector3d(i, 2.0 * i, 1.0));
  EXPECT_FALSE(FitPlane(line, Eigen::Vector3d::Zero()).valid);
}

// 100 Gaussian points: the moments of all of them, and of the two parts that `in_first`
// splits them into.
struct SplitMoments {
  PointMoments all, first, second;
};
template <typename InFirst>
SplitMoments SplitSample(unsigned seed, InFirst in_first) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  SplitMoments m;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d p(gauss(rng) + 5.0, gauss(rng), 3.0 * gauss(rng));
    m.all.Add(p);
    (in_first(i) ? m.first : m.second).Add(p);
  }
  return m;
}

TEST(PointMoments, MergeEqualsAddingAllPoints) {
  const SplitMoments m = SplitSample(3, [](int i) { return i < 37; });
  PointMoments merged = m.first;
  merged.Merge(m.second);
  EXPECT_DOUBLE_EQ(merged.count, m.all.count);
  EXPECT_TRUE(merged.mean.isApprox(m.all.mean, 1e-12));
  EXPECT_TRUE(merged.scatter.isApprox(m.all.scatter, 1e-10));
  PointMoments empty;
  empty.Merge(m.first);
  EXPECT_TRUE(empty.mean.isApprox(m.first.mean));
}

TEST(PointMoments, RemoveUndoesMerge) {
  const SplitMoments m = SplitSample(5, [](int i) { return i % 3 == 0; });
  PointMoments rest = m.all;
  rest.Remove(m.second);
  EXPECT_DOUBLE_EQ(rest.count, m.first.count);
  EXPECT_TRUE(rest.mean.isApprox(m.first.mean, 1e-12));
  EXPECT_TRUE(rest.scatter.isApprox(m.first.scatter, 1e-10));
  rest.Remove(m.first);  // nothing left
  EXPECT_EQ(rest.count, 0.0);
  EXPECT_TRUE(rest.scatter.isZero());
  PointMoments same = m.all;
  same.Remove(PointMoments{});
  EXPECT_TRUE(same.scatter.isApprox(m.all.scatter));
}

TEST(PointMoments, MeanSquaredDistanceIsThatOfThePoints) {
  const Plane plane{Eigen::Vector3d(0.0, 0.6, 0.8), -1.0};
  PointMoments moments;
  double sum = 0.0;
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d p(gauss(rng), gauss(rng), gauss(rng) + 1.0);
    moments.Add(p);
    sum += plane.SignedDistance(p) * plane.SignedDistance(p);
  }
  EXPECT_NEAR(moments.MeanSquaredDistance(plane), sum / 50, 1e-12);
  EXPECT_EQ(PointMoments{}.MeanSquaredDistance(plane), 0.0);
}

TEST(UnorientedAngle, IgnoresTheNormalsSign) {
  EXPECT_NEAR(UnorientedAngle({0, 0, 1}, {0, 0, -1}), 0.0, 1e-12);
  EXPECT_NEAR(UnorientedAngle({1, 0, 0}, {0, 1, 0}), M_PI / 2, 1e-12);
  EXPECT_NEAR(UnorientedAngle({1, 0, 0}, {-1, 1, 0}), M_PI / 4, 1e-12);
}

}  // namespace
}  // namespace planegrip

namespace planegrip {
namespace {

TEST(ComputeSmallestEigenpair, MatchesEigensSolverOnRandomPlaneLikeMatrices) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 5000; ++trial) {
    // Random rotation, eigenvalues spanning flat (1e-9) to round (1) shapes.
    const Eigen::Matrix3d R = testing::RandomRotation(rng);
    Eigen::Vector3d lambda = testing::RandomPlaneLikeEigenvalues(rng);
    if (trial % 3 == 0) lambda(0) = lambda(1) * (0.5 + 0.5 * std::abs(uniform(rng)));
    const Eigen::Matrix3d m = R * lambda.asDiagonal() * R.transpose();
    const SmallestEigenpair dut = ComputeSmallestEigenpair(m);
    ASSERT_TRUE(dut.valid) << trial;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> reference(m);
    const Eigen::Vector3d expected = reference.eigenvalues();
    const bool flat = expected(0) < 0.1 * expected(1);
    EXPECT_NEAR(dut.smallest, expected(0), (flat ? 1e-12 : 1e-10) * expected(2)) << trial;
    EXPECT_NEAR(dut.middle, expected(1), 1e-9 * expected(2)) << trial;
    EXPECT_NEAR(dut.largest, expected(2), 1e-9 * expected(2)) << trial;
    // The vector: M v = lambda_0 v, unless lambda_0 and lambda_1 nearly coincide.
    if (expected(1) - expected(0) > 1e-3 * expected(2)) {
      EXPECT_LT((m * dut.vector - dut.smallest * dut.vector).norm(), 1e-9 * expected(2)) << trial;
      EXPECT_NEAR(std::abs(dut.vector.dot(reference.eigenvectors().col(0))), 1.0, 1e-6) << trial;
    }
  }
}

TEST(ComputeSmallestEigenpair, ARelativeToleranceKeepsPlaneFitsAccurate) {
  // Plane-like matrices (lambda_0 at most a tenth of lambda_1), as the detector's cells
  // give: lambda_0 within 1e-7 of itself and the normal within 1e-7 rad at 1e-4.
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::uniform_real_distribution<double> log_scale(-9.0, -1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Matrix3d R =
        Eigen::Quaterniond(uniform(rng), uniform(rng), uniform(rng), uniform(rng))
            .normalized()
            .toRotationMatrix();
    const Eigen::Vector3d lambda(0.2 * std::pow(10.0, log_scale(rng)), 0.2 + uniform(rng) * 0.1,
                                 0.5 + uniform(rng) * 0.4);
    const Eigen::Matrix3d m = R * lambda.asDiagonal() * R.transpose();
    const SmallestEigenpair dut =
        ComputeSmallestEigenpair(m, std::numeric_limits<double>::infinity(), 16, 1e-4);
    ASSERT_TRUE(dut.valid) << trial;
    EXPECT_NEAR(dut.smallest, lambda(0), 1e-7 * lambda(0) + 1e-15) << trial;
    EXPECT_GT(std::abs(dut.vector.dot(R.col(0))), std::cos(1e-7)) << trial;
  }
}

TEST(ComputeSmallestEigenpair, RankBelowTwoIsInvalid) {
  EXPECT_FALSE(ComputeSmallestEigenpair(Eigen::Matrix3d::Zero()).valid);
  const Eigen::Vector3d line(1, 2, 3);
  EXPECT_FALSE(ComputeSmallestEigenpair(line * line.transpose()).valid);
  EXPECT_TRUE(ComputeSmallestEigenpair(Eigen::Vector3d(0, 1, 2).asDiagonal()).valid);
}

}  // namespace
}  // namespace planegrip

namespace planegrip {
namespace {

TEST(ComputeSmallestEigenpair, StopsOnceTheSmallestEigenvalueIsAboveTheLimit) {
  const Eigen::Matrix3d m = Eigen::Vector3d(0.5, 1.0, 2.0).asDiagonal();
  const SmallestEigenpair above = ComputeSmallestEigenpair(m, 0.1);
  EXPECT_TRUE(above.above_limit);
  EXPECT_FALSE(above.valid);
  EXPECT_GT(above.smallest, 0.1);
  EXPECT_LE(above.smallest, 0.5 + 1e-12);  // a lower bound of lambda_0
  const SmallestEigenpair below = ComputeSmallestEigenpair(m, 0.6);
  EXPECT_FALSE(below.above_limit);
  EXPECT_TRUE(below.valid);
  EXPECT_NEAR(below.smallest, 0.5, 1e-12);
}

}  // namespace
}  // namespace planegrip
