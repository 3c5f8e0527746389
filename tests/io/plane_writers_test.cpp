#include "planegrip/io/plane_writers.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "planegrip/io/file_bytes.hpp"
#include "support/temp_dir.hpp"

namespace planegrip::io {
namespace {

// A 4 x 2 cloud with two planes: left half label 1, right half label 2, one pixel invalid.
struct Fixture {
  sensor::OrganizedCloud cloud;
  perception::PlaneDetection detection;
  Fixture() {
    cloud.Resize(4, 2);
    for (int i = 0; i < 8; ++i) {
      cloud.x[i] = 0.1f * (i % 4), cloud.y[i] = 0.1f * (i / 4), cloud.z[i] = 1.0f;
    }
    cloud.z[7] = cloud.x[7] = cloud.y[7] = NAN;
    detection.status = perception::DetectionStatus::kOk;
    detection.width = 4, detection.height = 2;
    detection.labels = {1, 1, 2, 2, 1, 1, 2, 0};
    detection.planes.resize(2);
    detection.planes[0].pixels = 4;
    detection.planes[0].plane.normal = {0, 0, -1};
    detection.planes[0].plane.offset_m = 1.0;
    detection.planes[1].pixels = 3;
    detection.hull_points_m = {{0, 0, 1}, {0.1, 0, 1}, {0.1, 0.1, 1}};
    detection.planes[0].hull_begin = 0;
    detection.planes[0].hull_size = 3;
  }
};

TEST(PlanesToJson, HasTheDocumentedFields) {
  Fixture f;
  const nlohmann::json dut = PlanesToJson(f.detection);
  EXPECT_EQ(dut["status"], "ok");
  ASSERT_EQ(dut["planes"].size(), 2u);
  const nlohmann::json& p = dut["planes"][0];
  for (const char* key : {"normal", "offset_m", "centroid_m", "pixels", "area_m2", "rms_m",
                          "hull_m", "covariance", "rectangle"}) {
    EXPECT_TRUE(p.contains(key)) << key;
  }
  EXPECT_EQ(p["normal"][2], -1.0);
  EXPECT_EQ(p["hull_m"].size(), 3u);
  EXPECT_EQ(p["hull_m"][1][0], 0.1);
  EXPECT_EQ(dut["planes"][1]["hull_m"].size(), 0u);
}

TEST(WritePlanesPly, WritesOneVertexPerLabelledPixel) {
  Fixture f;
  testing::TempDir dir;
  WritePlanesPly(dir.File("p.ply"), f.cloud, f.detection);
  const std::vector<uint8_t> bytes = ReadFileBytes(dir.File("p.ply"));
  const std::string text(bytes.begin(), bytes.end());
  ASSERT_NE(text.find("element vertex 7\n"), std::string::npos);
  const size_t end = text.find("end_header\n") + 11;
  EXPECT_EQ(bytes.size() - end, 7u * 19u);  // 3 floats, 3 colours, 1 int
  float x;
  std::memcpy(&x, bytes.data() + end + 19, 4);  // second vertex: pixel 1
  EXPECT_FLOAT_EQ(x, 0.1f);
}

TEST(RenderOverlay, ColoursPlanesAndLeavesInvalidPixelsBlack) {
  Fixture f;
  const std::vector<uint8_t> dut = RenderOverlay(f.cloud, f.detection);
  ASSERT_EQ(dut.size(), 8u * 3u);
  EXPECT_EQ(dut[21], 0);  // pixel 7 invalid: black in all three channels
  EXPECT_EQ(dut[22], 0);
  EXPECT_EQ(dut[23], 0);
  // Pixel 0 (plane 1) and pixel 3 (plane 2) differ in colour.
  EXPECT_NE(std::vector<uint8_t>(dut.begin(), dut.begin() + 3),
            std::vector<uint8_t>(dut.begin() + 9, dut.begin() + 12));
}

TEST(LabelColor, NeighbouringLabelsGetDistinctColours) {
  std::set<std::vector<uint8_t>> seen;
  for (int label = 1; label <= 64; ++label) {
    uint8_t rgb[3];
    LabelColor(label, rgb);
    seen.insert({rgb[0], rgb[1], rgb[2]});
  }
  EXPECT_EQ(seen.size(), 64u);
}

}  // namespace
}  // namespace planegrip::io
