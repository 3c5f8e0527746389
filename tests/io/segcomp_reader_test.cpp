#include "planegrip/io/segcomp_reader.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "planegrip/core/error.hpp"
#include "planegrip/core/plane.hpp"
#include "support/errors.hpp"
#include "support/temp_dir.hpp"
#include "support/test_data.hpp"

namespace planegrip::io {
namespace {

std::vector<uint8_t> Raster(uint32_t width, uint32_t height, uint32_t depth,
                            const std::vector<uint8_t>& pixels, uint32_t magic = 0x59a66a95u,
                            uint32_t type = 1) {
  const uint32_t words[8] = {magic, width, height, depth, width * height, type, 0, 0};
  std::vector<uint8_t> out;
  for (uint32_t w : words) {
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<uint8_t>(w >> shift));
  }
  out.insert(out.end(), pixels.begin(), pixels.end());
  return out;
}

TEST(ReadSunRaster, ReadsAnEightBitImageAndDropsRowPadding) {
  testing::TempDir dir;
  // Width 3: rows are padded to 4 bytes (16-bit boundary).
  const std::vector<uint8_t> padded = {1, 2, 3, 0, 4, 5, 6, 0};
  const SunRaster dut = ReadSunRaster(dir.Write("r.range", Raster(3, 2, 8, padded)));
  EXPECT_EQ(dut.width, 3);
  EXPECT_EQ(dut.height, 2);
  EXPECT_EQ(dut.pixels, (std::vector<uint8_t>{1, 2, 3, 4, 5, 6}));
}

TEST(ReadSunRaster, RejectsBadFilesByWhatIsWrong) {
  testing::TempDir dir;
  const auto message = [&](const std::vector<uint8_t>& bytes) {
    return testing::InputErrorOf([&] { ReadSunRaster(dir.Write("bad.range", bytes)); });
  };
  const std::vector<uint8_t> four(4, 9);
  EXPECT_NE(message({1, 2, 3}).find("too short"), std::string::npos);
  EXPECT_NE(message(Raster(2, 2, 8, four, 0x12345678u)).find("magic"), std::string::npos);
  EXPECT_NE(message(Raster(2, 2, 24, four)).find("depth"), std::string::npos);
  EXPECT_NE(message(Raster(2, 2, 8, four, 0x59a66a95u, 2)).find("RLE"), std::string::npos);
  EXPECT_NE(message(Raster(100000, 2, 8, four)).find("dimensions"), std::string::npos);
  EXPECT_NE(message(Raster(20, 20, 8, four)).find("truncated"), std::string::npos);
}

TEST(SegCompCalibration, FollowsTheImageNumber) {
  EXPECT_EQ(SegCompImageNumber("/a/b/abw.test.19.range"), 19);
  EXPECT_EQ(SegCompImageNumber("abw.test.3.gt-seg"), 3);
  EXPECT_EQ(SegCompImageNumber("scan.range"), -1);
  EXPECT_DOUBLE_EQ(SegCompCalibrationForImage(19).offset, 785.410786);
  EXPECT_DOUBLE_EQ(SegCompCalibrationForImage(3).offset, 771.016866);
}

TEST(SegCompRangeToCloud, AppliesTheReadmeFormula) {
  SunRaster raster{512, 512, std::vector<uint8_t>(512 * 512, 0)};
  const int r = 100, c = 300, v = 180;
  raster.pixels[r * 512 + c] = v;
  const SegCompCalibration cal = SegCompCalibrationForImage(4);
  const sensor::OrganizedCloud dut = SegCompRangeToCloud(raster, cal);
  const size_t i = r * 512 + c;
  const double s = v / cal.scal + cal.offset;
  EXPECT_NEAR(dut.x[i], (c - 255) * s / std::abs(cal.f) * 1e-3, 1e-6);
  EXPECT_NEAR(dut.y[i], (255 - r) / cal.c * s / std::abs(cal.f) * 1e-3, 1e-6);
  EXPECT_NEAR(dut.z[i], (255 - v) / cal.scal * 1e-3, 1e-6);
  EXPECT_FALSE(dut.IsValid(0));
  // The viewpoint sees the point along its ray: depth from it along Z is the range s.
  EXPECT_NEAR(dut.viewpoint_m.z() - dut.z[i], s * 1e-3, 1e-5);
}

TEST(ReadSegCompRange, GroundTruthPlanesFitToAboutHalfAMillimetre) {
  PLANEGRIP_REQUIRE_DATA("segcomp-abw/abw.test.0.range");
  const sensor::OrganizedCloud cloud =
      ReadSegCompRange(testing::DataFile("segcomp-abw/abw.test.0.range"));
  const SunRaster truth = ReadSunRaster(testing::DataFile("segcomp-abw/abw.test.0.gt-seg"));
  ASSERT_EQ(cloud.size(), truth.pixels.size());
  std::vector<PointMoments> regions(256);
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (truth.pixels[i] >= 10 && cloud.IsValid(i)) {
      regions[truth.pixels[i]].Add(cloud.Point(i).cast<double>());
    }
  }
  std::vector<double> rms;
  for (const PointMoments& m : regions) {
    if (m.count < 500) continue;
    rms.push_back(FitPlane(m, cloud.viewpoint_m.cast<double>()).rms_m);
  }
  ASSERT_GE(rms.size(), 10u);
  std::sort(rms.begin(), rms.end());
  EXPECT_LT(rms[rms.size() / 2], 0.0008);  // README: median about 0.5 mm
}

}  // namespace
}  // namespace planegrip::io
