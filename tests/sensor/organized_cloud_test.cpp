#include <gtest/gtest.h>

#include "planegrip/core/error.hpp"
#include "planegrip/sensor/organized_cloud.hpp"

namespace planegrip::sensor {
namespace {

TEST(BackProject, FollowsThePinholeModelAndMarksZeroInvalid) {
  const PinholeCamera camera{4, 3, 100.0, 200.0, 1.5, 1.0};
  DepthImage depth{4, 3, std::vector<uint16_t>(12, 2000)};
  depth.data[5] = 0;  // (u, v) = (1, 1)
  OrganizedCloud dut;
  BackProject(depth, camera, 0.001, &dut);
  ASSERT_EQ(dut.size(), 12u);
  EXPECT_FALSE(dut.IsValid(5));
  const size_t i = 2 * 4 + 3;  // (u, v) = (3, 2)
  EXPECT_TRUE(dut.IsValid(i));
  EXPECT_FLOAT_EQ(dut.z[i], 2.0f);
  EXPECT_FLOAT_EQ(dut.x[i], (3 - 1.5f) * 2.0f / 100.0f);
  EXPECT_FLOAT_EQ(dut.y[i], (2 - 1.0f) * 2.0f / 200.0f);
}

TEST(BackProject, ReusesStorageAndRejectsSizeMismatch) {
  const PinholeCamera camera{4, 3, 100.0, 100.0, 1.5, 1.0};
  DepthImage depth{4, 3, std::vector<uint16_t>(12, 1000)};
  OrganizedCloud dut;
  BackProject(depth, camera, 0.001, &dut);
  const float* storage = dut.z.data();
  BackProject(depth, camera, 0.001, &dut);
  EXPECT_EQ(dut.z.data(), storage);
  const PinholeCamera other{5, 3, 100.0, 100.0, 2.0, 1.0};
  EXPECT_THROW(BackProject(depth, other, 0.001, &dut), InputError);
}

}  // namespace
}  // namespace planegrip::sensor
