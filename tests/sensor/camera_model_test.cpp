#include <gtest/gtest.h>

#include "planegrip/core/error.hpp"
#include "planegrip/sensor/camera_model.hpp"

namespace planegrip::sensor {
namespace {

TEST(CameraFromFov, GivesThePicoFlexIntrinsics) {
  const PinholeCamera dut = CameraFromFov(224, 171, 60.0 * M_PI / 180, 45.0 * M_PI / 180);
  EXPECT_EQ(dut.width_px, 224);
  EXPECT_EQ(dut.height_px, 171);
  EXPECT_NEAR(dut.fx_px, 112.0 / std::tan(30.0 * M_PI / 180), 1e-9);  // 193.99 px
  EXPECT_NEAR(dut.fy_px, 85.5 / std::tan(22.5 * M_PI / 180), 1e-9);   // 206.42 px
  EXPECT_DOUBLE_EQ(dut.cx_px, 111.5);
  EXPECT_DOUBLE_EQ(dut.cy_px, 85.0);
}

TEST(CameraFromFov, RejectsBadArguments) {
  EXPECT_THROW(CameraFromFov(0, 171, 1.0, 1.0), InputError);
  EXPECT_THROW(CameraFromFov(224, 171, 0.0, 1.0), InputError);
  EXPECT_THROW(CameraFromFov(224, 171, 1.0, M_PI), InputError);
}

TEST(ValidateCamera, NamesWhatIsWrong) {
  PinholeCamera camera{640, 480, 525, 525, 320, 240};
  EXPECT_NO_THROW(ValidateCamera(camera, "cam.yaml"));
  camera.fx_px = -1;
  try {
    ValidateCamera(camera, "cam.yaml");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cam.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("focal"), std::string::npos);
  }
  camera.fx_px = 525;
  camera.width_px = 100000;
  EXPECT_THROW(ValidateCamera(camera, "x"), InputError);
}

TEST(DepthNoiseModel, GrowsWithRange) {
  DepthNoiseModel dut{0.001, 0.01, 0.002};
  EXPECT_DOUBLE_EQ(dut.Sigma(0.0), 0.001);
  EXPECT_DOUBLE_EQ(dut.Sigma(2.0), 0.001 + 0.02 + 0.008);
}

}  // namespace
}  // namespace planegrip::sensor
