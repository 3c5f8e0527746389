#include "planegrip/core/eigen_batch.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "planegrip/core/plane.hpp"
#include "support/random_shapes.hpp"

namespace planegrip {
namespace {

// A batch of `count` matrices in a structure of arrays with room for padding.
struct Batch {
  explicit Batch(int count) : stride(count + 1), data(kEigenBatchFields * stride, -7.0) {}
  void Set(int i, const Eigen::Matrix3d& m, double limit) {
    at(kBatchM00, i) = m(0, 0), at(kBatchM11, i) = m(1, 1), at(kBatchM22, i) = m(2, 2);
    at(kBatchM01, i) = m(0, 1), at(kBatchM12, i) = m(1, 2), at(kBatchM02, i) = m(0, 2);
    at(kBatchLimit, i) = limit;
  }
  double& at(int field, int i) { return data[field * stride + i]; }
  size_t stride;
  std::vector<double> data;
};

TEST(SolveEigenBatch, AgreesWithTheScalarSolverOnPlaneLikeMatrices) {
  // Plane-like shapes (flat, 1e-9, to round) in random orientations, an odd count (padded).
  std::mt19937 rng(5);
  constexpr int kCount = 2001;
  Batch batch(kCount);
  std::vector<Eigen::Matrix3d> matrices;
  for (int i = 0; i < kCount; ++i) {
    const Eigen::Matrix3d R = testing::RandomRotation(rng);
    const Eigen::Vector3d lambda = testing::RandomPlaneLikeEigenvalues(rng);
    const Eigen::Matrix3d m = R * lambda.asDiagonal() * R.transpose();
    matrices.push_back(m);
    batch.Set(i, m, std::numeric_limits<double>::infinity());
  }
  SolveEigenBatch(batch.data.data(), batch.stride, kCount, 6, 1e-4);
  for (int i = 0; i < kCount; ++i) {
    const SmallestEigenpair expected = ComputeSmallestEigenpair(matrices[i]);
    ASSERT_TRUE(expected.valid);
    // A plane's shape (lambda_0 well below lambda_1): as the scalar solver to 1e-8 of the
    // largest, the normal to a microradian. Where lambda_0 and lambda_1 nearly coincide, Newton
    // converges only linearly and the relative tolerance stops it sooner: to 1e-6.
    const double scale = expected.largest;
    const bool flat = expected.smallest < 0.1 * expected.middle;
    const double tolerance = (flat ? 1e-8 : 1e-6) * scale;
    EXPECT_NEAR(batch.at(kBatchLambda0, i), expected.smallest, tolerance) << i;
    EXPECT_NEAR(batch.at(kBatchLambda1, i), expected.middle, tolerance) << i;
    EXPECT_NEAR(batch.at(kBatchLambda2, i), expected.largest, tolerance) << i;
    const Eigen::Vector3d n(batch.at(kBatchNx, i), batch.at(kBatchNy, i), batch.at(kBatchNz, i));
    EXPECT_NEAR(n.norm(), 1.0, 1e-12) << i;
    if (flat) {
      EXPECT_NEAR(std::abs(n.dot(expected.vector)), 1.0, 1e-12) << i;
    }
  }
}

TEST(SolveEigenBatch, RankBelowTwoOrNaNIsNotAnEigenpairAndTheLimitStopsEarly) {
  Batch batch(3);
  const Eigen::Matrix3d line = Eigen::Vector3d(1, 0, 0).asDiagonal();  // rank one
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(0, 0) = std::numeric_limits<double>::quiet_NaN();
  // A thick, round shape (lambda_0 0.3) against a limit of 0.01: lambda_0 only bounded.
  const Eigen::Matrix3d round = Eigen::Vector3d(0.3, 0.5, 0.9).asDiagonal();
  batch.Set(0, line, 1.0);
  batch.Set(1, nan, 1.0);
  batch.Set(2, round, 0.01);
  SolveEigenBatch(batch.data.data(), batch.stride, 3, 6, 1e-4);
  EXPECT_TRUE(std::isnan(batch.at(kBatchLambda0, 0)));
  EXPECT_TRUE(std::isnan(batch.at(kBatchLambda0, 1)));
  EXPECT_GT(batch.at(kBatchLambda0, 2), 0.01);  // above the limit: not planar
  // The padding went into entry 3.
  EXPECT_EQ(batch.at(kBatchM00, 3), 1.0);
  EXPECT_EQ(batch.at(kBatchM01, 3), 0.0);
}

}  // namespace
}  // namespace planegrip
