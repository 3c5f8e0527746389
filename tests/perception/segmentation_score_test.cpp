#include "planegrip/perception/segmentation_score.hpp"

#include <gtest/gtest.h>

#include "planegrip/core/error.hpp"

namespace planegrip::perception {
namespace {

// Label images of 10 x 10 built from rectangles.
struct Images {
  std::vector<uint16_t> machine = std::vector<uint16_t>(100, 0);
  std::vector<uint8_t> truth = std::vector<uint8_t>(100, 0);
  void Truth(int label, int x0, int y0, int x1, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) truth[y * 10 + x] = label;
  }
  void Machine(int label, int x0, int y0, int x1, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) machine[y * 10 + x] = label;
  }
};

TEST(ScoreSegmentation, ClassifiesCorrectOverUnderMissedAndNoise) {
  Images im;
  im.Truth(10, 0, 0, 5, 5);   // A: found as it is (correct)
  im.Truth(11, 5, 0, 10, 5);  // B: split in two (over)
  im.Truth(12, 0, 5, 3, 10);  // C and D: merged into one (under)
  im.Truth(13, 3, 5, 6, 10);
  im.Truth(14, 6, 5, 10, 8);  // E: not found (missed)
  im.Truth(1, 6, 8, 10, 10);  // not a region
  im.Machine(1, 0, 0, 5, 5);
  im.Machine(2, 5, 0, 8, 5);
  im.Machine(3, 8, 0, 10, 5);
  im.Machine(4, 0, 5, 6, 10);
  im.Machine(5, 6, 8, 10, 10);  // over a non-region: noise
  const SegmentationScore dut = ScoreSegmentation(im.machine, im.truth, 0.8);
  EXPECT_EQ(dut.truth_regions, 5);
  EXPECT_EQ(dut.machine_regions, 5);
  EXPECT_EQ(dut.correct, 1);
  EXPECT_EQ(dut.over, 1);
  EXPECT_EQ(dut.under, 1);
  EXPECT_EQ(dut.missed, 1);
  EXPECT_EQ(dut.noise, 1);
  ASSERT_EQ(dut.correct_pairs.size(), 1u);
  EXPECT_EQ(dut.correct_pairs[0], std::make_pair(1, 10));
  ASSERT_EQ(dut.truth.size(), 5u);
  EXPECT_EQ(dut.truth[0].label, 10);
  EXPECT_EQ(dut.truth[0].pixels, 25);
  EXPECT_TRUE(dut.truth[0].correct);
  EXPECT_FALSE(dut.truth[1].correct);  // the over-segmented one
}

TEST(ScoreSegmentation, ToleranceDecidesABorderlineMatch) {
  Images im;
  im.Truth(10, 0, 0, 10, 10);
  im.Machine(1, 0, 0, 10, 9);  // 90 % of the truth region
  EXPECT_EQ(ScoreSegmentation(im.machine, im.truth, 0.8).correct, 1);
  EXPECT_EQ(ScoreSegmentation(im.machine, im.truth, 0.95).correct, 0);
  EXPECT_EQ(ScoreSegmentation(im.machine, im.truth, 0.95).missed, 1);
}

TEST(ScoreSegmentation, RejectsMismatchedSizesAndBadTolerance) {
  EXPECT_THROW(ScoreSegmentation(std::vector<uint16_t>(4), std::vector<uint8_t>(5), 0.8),
               InputError);
  EXPECT_THROW(ScoreSegmentation(std::vector<uint16_t>(4), std::vector<uint8_t>(4), 0.5),
               InputError);
}

TEST(ScoreDetection, OrientationErrorIsTheAngleToTheTruthPlane) {
  // A 10 x 10 cloud on the plane z = 1 + 0.1 x; the detection claims z-normal.
  sensor::OrganizedCloud cloud;
  cloud.Resize(10, 10);
  for (int i = 0; i < 100; ++i) {
    cloud.x[i] = (i % 10) * 0.01f;
    cloud.y[i] = (i / 10) * 0.01f;
    cloud.z[i] = 1.0f + 0.1f * cloud.x[i];
  }
  PlaneDetection detection;
  detection.labels.assign(100, 1);
  detection.planes.resize(1);
  detection.planes[0].plane.normal = Eigen::Vector3d(0, 0, -1);
  const std::vector<uint8_t> truth(100, 10);
  const SegmentationScore dut = ScoreDetection(detection, cloud, truth, 0.8);
  ASSERT_EQ(dut.correct, 1);
  EXPECT_NEAR(dut.orientation_error_rad, std::atan(0.1), 1e-5);
  ASSERT_EQ(dut.pair_orientation_errors_rad.size(), 1u);
  EXPECT_NEAR(dut.pair_orientation_errors_rad[0], std::atan(0.1), 1e-5);
}

}  // namespace
}  // namespace planegrip::perception
