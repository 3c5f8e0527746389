#include "planegrip/io/png_io.hpp"

#include <gtest/gtest.h>

#include "planegrip/core/error.hpp"
#include "planegrip/io/file_bytes.hpp"
#include "support/temp_dir.hpp"
#include "support/test_data.hpp"

namespace planegrip::io {
namespace {

TEST(DepthPng, RoundTripsSixteenBitValues) {
  testing::TempDir dir;
  std::vector<uint16_t> pixels(37 * 11);
  for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<uint16_t>(i * 977 % 65536);
  WriteGray16Png(dir.File("d.png"), 37, 11, pixels);
  const sensor::DepthImage dut = ReadDepthPng(dir.File("d.png"));
  EXPECT_EQ(dut.width, 37);
  EXPECT_EQ(dut.height, 11);
  EXPECT_EQ(dut.data, pixels);
}

TEST(DepthPng, RejectsEightBitAndColourImages) {
  testing::TempDir dir;
  WriteRgbPng(dir.File("rgb.png"), 4, 4, std::vector<uint8_t>(48, 7));
  try {
    ReadDepthPng(dir.File("rgb.png"));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rgb.png"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("16-bit"), std::string::npos);
  }
}

TEST(DepthPng, RejectsMissingNonPngAndTruncatedFiles) {
  testing::TempDir dir;
  EXPECT_THROW(ReadDepthPng(dir.File("none.png")), InputError);
  EXPECT_THROW(ReadDepthPng(dir.Write("text.png", "hello, not a png")), InputError);
  WriteGray16Png(dir.File("d.png"), 64, 64, std::vector<uint16_t>(64 * 64, 1234));
  std::vector<uint8_t> bytes = ReadFileBytes(dir.File("d.png"));
  bytes.resize(bytes.size() / 2);
  EXPECT_THROW(ReadDepthPng(dir.Write("half.png", bytes)), InputError);
}

TEST(DepthPng, ReadsTheKinectFrame) {
  PLANEGRIP_REQUIRE_DATA("kinect-box/box_142255.814212_depth_mm.png");
  const sensor::DepthImage dut =
      ReadDepthPng(testing::DataFile("kinect-box/box_142255.814212_depth_mm.png"));
  ASSERT_EQ(dut.width, 640);
  ASSERT_EQ(dut.height, 480);
  size_t valid = 0;
  uint16_t lo = 65535, hi = 0;
  for (uint16_t d : dut.data) {
    if (d == 0) continue;
    ++valid, lo = std::min(lo, d), hi = std::max(hi, d);
  }
  EXPECT_NEAR(static_cast<double>(valid) / dut.data.size(), 0.88, 0.03);  // data README
  EXPECT_GE(lo, 600);
  EXPECT_LE(hi, 1800);
}

TEST(WritePng, RejectsABufferOfTheWrongSize) {
  testing::TempDir dir;
  EXPECT_THROW(WriteGray16Png(dir.File("x.png"), 4, 4, std::vector<uint16_t>(15)), InputError);
  EXPECT_THROW(WriteRgbPng(dir.File("x.png"), 0, 4, {}), InputError);
}

}  // namespace
}  // namespace planegrip::io
