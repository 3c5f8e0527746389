// The detector on real data recorded by others (../shared/data): Kinect frames of a box and
// the SegComp ABW images with ground truth.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <set>
#include <vector>

#include "planegrip/io/pcd_reader.hpp"
#include "planegrip/io/png_io.hpp"
#include "planegrip/io/segcomp_reader.hpp"
#include "planegrip/io/yaml_config.hpp"
#include "planegrip/perception/plane_detector.hpp"
#include "planegrip/perception/segmentation_score.hpp"
#include "support/test_data.hpp"

namespace planegrip::perception {
namespace {

constexpr double kDeg = M_PI / 180.0;
const char* kBoxFrames[] = {"kinect-box/box_142255.814212_depth_mm.png",
                            "kinect-box/box_142256.068683_depth_mm.png",
                            "kinect-box/box_142256.332395_depth_mm.png"};

PlaneDetection DetectKinectFrame(const std::string& relative) {
  const sensor::DepthSensorConfig sensor = io::LoadDepthSensorConfig(
      std::string(PLANEGRIP_SOURCE_DIR) + "/config/sensors/kinect_box.yaml");
  sensor::OrganizedCloud cloud;
  sensor::BackProject(io::ReadDepthPng(testing::DataFile(relative)), sensor.camera,
                      sensor.depth_scale_m, &cloud);
  PlaneDetectorConfig config = DetectorPreset("kinect");
  config.noise = sensor.noise;
  PlaneDetection result;
  PlaneDetector(config).Detect(cloud, &result);
  return result;
}

struct BoxPlanes {
  const DetectedPlane* floor = nullptr;
  const DetectedPlane* top = nullptr;
  std::vector<const DetectedPlane*> sides;
};

// The floor is the largest plane; the box's top is parallel to it, 5-30 cm above, small; its
// sides are small planes perpendicular to the floor next to the top.
BoxPlanes FindBox(const PlaneDetection& detection, double angle_tol_rad) {
  BoxPlanes box;
  if (detection.planes.empty()) return box;
  box.floor = &detection.planes[0];
  const Eigen::Vector3d up = box.floor->plane.normal;
  for (const DetectedPlane& p : detection.planes) {
    const double height = box.floor->plane.offset_m - p.plane.offset_m;
    if (&p != box.floor && UnorientedAngle(p.plane.normal, up) < angle_tol_rad && height > 0.05 &&
        height < 0.30 && p.area_m2 < 0.1 && box.top == nullptr) {
      box.top = &p;
    }
  }
  if (box.top == nullptr) return box;
  for (const DetectedPlane& p : detection.planes) {
    if (std::abs(UnorientedAngle(p.plane.normal, up) - M_PI / 2) < angle_tol_rad &&
        (p.centroid_m - box.top->centroid_m).norm() < 0.25 && p.area_m2 < 0.1) {
      box.sides.push_back(&p);
    }
  }
  return box;
}

TEST(KinectBox, FloorIsOnePlaneAndTheBoxHasATopAndTwoSides) {
  for (const char* frame : kBoxFrames) {
    PLANEGRIP_REQUIRE_DATA(frame);
    const PlaneDetection detection = DetectKinectFrame(frame);
    ASSERT_EQ(detection.status, DetectionStatus::kOk) << frame;
    const BoxPlanes box = FindBox(detection, 3 * kDeg);
    ASSERT_NE(box.floor, nullptr) << frame;
    // One floor: no other large plane parallel to it at the same height.
    for (const DetectedPlane& p : detection.planes) {
      if (&p == box.floor) continue;
      const bool same_plane = UnorientedAngle(p.plane.normal, box.floor->plane.normal) < 3 * kDeg &&
                              std::abs(p.plane.offset_m - box.floor->plane.offset_m) < 0.02;
      EXPECT_FALSE(same_plane && p.pixels > 2000) << frame << ": floor split";
    }
    EXPECT_GT(box.floor->pixels, 150000) << frame;
    ASSERT_NE(box.top, nullptr) << frame << ": no box top parallel to the floor";
    EXPECT_GE(box.sides.size(), 2u) << frame << ": box sides perpendicular to the floor";
  }
}

// The camera pans between these frames (every vertical plane turns about the floor normal by
// the same +0.8 deg, then +1.3 deg, while the floor and box top stay within 0.4 deg), so the
// frames must agree on what that motion cannot change: the angles between the large planes
// (8000 px and more: floor, laptop lid, the box behind, the box top) within 1 deg and the
// height of the box top above the floor within 5 mm. (The cabinet side at the right image
// border, 6000-7000 px seen obliquely and cut by the border, varies by 1.2 deg and is left
// out.)
TEST(KinectBox, ThreeConsecutiveFramesAgreeOnTheScenesGeometry) {
  std::vector<PlaneDetection> frames;
  for (const char* frame : kBoxFrames) {
    PLANEGRIP_REQUIRE_DATA(frame);
    frames.push_back(DetectKinectFrame(frame));
  }
  const auto match = [](const DetectedPlane& p, const PlaneDetection& other) {
    const DetectedPlane* best = nullptr;
    double best_score = 1e9;
    for (const DetectedPlane& q : other.planes) {
      if (q.pixels < 2000) continue;
      const double score =
          std::acos(std::min(1.0, p.plane.normal.dot(q.plane.normal))) / (5 * kDeg) +
          std::abs(p.plane.offset_m - q.plane.offset_m) / 0.03;
      if (score < best_score) best_score = score, best = &q;
    }
    return best_score < 1.0 ? best : nullptr;
  };
  std::vector<const DetectedPlane*> large;
  for (const DetectedPlane& p : frames[0].planes) {
    if (p.pixels >= 8000) large.push_back(&p);
  }
  ASSERT_GE(large.size(), 4u);
  for (size_t f = 1; f < frames.size(); ++f) {
    std::vector<const DetectedPlane*> matched;
    for (const DetectedPlane* p : large) {
      matched.push_back(match(*p, frames[f]));
      ASSERT_NE(matched.back(), nullptr)
          << "frame " << f << ": no plane like one of " << p->pixels << " px";
    }
    for (size_t a = 0; a < large.size(); ++a) {
      for (size_t b = a + 1; b < large.size(); ++b) {
        const double first =
            std::acos(std::clamp(large[a]->plane.normal.dot(large[b]->plane.normal), -1.0, 1.0));
        const double other = std::acos(
            std::clamp(matched[a]->plane.normal.dot(matched[b]->plane.normal), -1.0, 1.0));
        EXPECT_NEAR(first / kDeg, other / kDeg, 1.0)
            << "frame " << f << ", planes " << a << ", " << b;
      }
    }
    const BoxPlanes box0 = FindBox(frames[0], 3 * kDeg), box = FindBox(frames[f], 3 * kDeg);
    ASSERT_NE(box0.top, nullptr);
    ASSERT_NE(box.top, nullptr);
    EXPECT_NEAR(box0.floor->plane.offset_m - box0.top->plane.offset_m,
                box.floor->plane.offset_m - box.top->plane.offset_m, 0.005)
        << "frame " << f << ": box height";
    EXPECT_LT(std::acos(std::min(1.0, box0.floor->plane.normal.dot(box.floor->plane.normal))),
              1 * kDeg);
    EXPECT_NEAR(box0.floor->plane.offset_m, box.floor->plane.offset_m, 0.005);
  }
}

TEST(KinectBox, PcdAndPngOfTheSameFrameGiveTheSameFloor) {
  PLANEGRIP_REQUIRE_DATA("kinect-box/box_142255.814212.pcd");
  PLANEGRIP_REQUIRE_DATA(kBoxFrames[0]);
  const PlaneDetection from_png = DetectKinectFrame(kBoxFrames[0]);
  PlaneDetection from_pcd;
  PlaneDetector(DetectorPreset("kinect"))
      .Detect(io::ReadOrganizedPcd(testing::DataFile("kinect-box/box_142255.814212.pcd")),
              &from_pcd);
  ASSERT_FALSE(from_png.planes.empty());
  ASSERT_FALSE(from_pcd.planes.empty());
  const Plane& a = from_png.planes[0].plane;
  const Plane& b = from_pcd.planes[0].plane;
  EXPECT_LT(std::acos(std::min(1.0, a.normal.dot(b.normal))), 1 * kDeg);
  EXPECT_NEAR(a.offset_m, b.offset_m, 0.01);
}

TEST(MilkCarton, FloorIsFoundInThePcd) {
  PLANEGRIP_REQUIRE_DATA("kinect-box/milk_cartoon_all_small_clorox.pcd");
  PlaneDetection result;
  PlaneDetector(DetectorPreset("kinect"))
      .Detect(
          io::ReadOrganizedPcd(testing::DataFile("kinect-box/milk_cartoon_all_small_clorox.pcd")),
          &result);
  ASSERT_EQ(result.status, DetectionStatus::kOk);
  EXPECT_GT(result.planes[0].pixels, 100000);
  EXPECT_LT(result.planes[0].rms_m, 0.01);
}

struct AbwTotals {
  int images = 0;
  double truth = 0, correct = 0, orientation_rad = 0, over_under = 0, noise = 0;
};

// The scores of `config` on each of the ten tuning images found, and their sums in `totals`.
std::vector<AbwTotals> ScoreEachTuningImage(const PlaneDetectorConfig& config,
                                            AbwTotals* totals = nullptr) {
  PlaneDetector dut(config);
  PlaneDetection detection;
  std::vector<AbwTotals> images;
  AbwTotals t;
  for (int n = 0; n < 10; ++n) {
    const std::string base = testing::DataFile("segcomp-abw/abw.test." + std::to_string(n));
    if (!std::filesystem::exists(base + ".range")) continue;
    const sensor::OrganizedCloud cloud = io::ReadSegCompRange(base + ".range");
    const io::SunRaster gt = io::ReadSunRaster(base + ".gt-seg");
    dut.Detect(cloud, &detection);
    const SegmentationScore s = ScoreDetection(detection, cloud, gt.pixels, 0.8);
    AbwTotals image;
    image.images = 1;
    image.truth = s.truth_regions, image.correct = s.correct;
    image.orientation_rad = s.orientation_error_rad;
    image.over_under = s.over + s.under, image.noise = s.noise;
    images.push_back(image);
    t.truth += image.truth, t.correct += image.correct, t.orientation_rad += image.orientation_rad;
    t.over_under += image.over_under, t.noise += image.noise;
    ++t.images;
  }
  if (totals != nullptr) *totals = t;
  return images;
}

AbwTotals ScoreTuningImages(const PlaneDetectorConfig& config) {
  AbwTotals t;
  ScoreEachTuningImage(config, &t);
  return t;
}

// Regression floor on the ten tuning images (measured: docs/BENCHMARK.md); the issue's
// target is measured with `planegrip eval-segcomp`.
TEST(SegCompAbw, ScoresOnTheTuningImages) {
  PLANEGRIP_REQUIRE_DATA("segcomp-abw/abw.test.0.range");
  const AbwTotals t = ScoreTuningImages(DetectorPreset("segcomp-abw"));
  ASSERT_EQ(t.images, 10);
  EXPECT_GE(t.correct / t.truth, 0.87);
  EXPECT_LT(t.orientation_rad / t.images, 1.35 * kDeg);
  EXPECT_LE(t.noise / t.images, 0.8);
  EXPECT_LE(t.over_under / t.images, 0.3);
}

// The measure of accuracy on scans the preset was not tuned on: leave one image out
// over the cross-validation grid (scripts/segcomp-loo.py does the same through the command
// line): for each image, the grid point best on the other nine (most correct, then fewest
// over- plus under-segmentations, then least noise, then the grid's order) scored on it.
// Measured: 171 of 192 (89.1 %), over + under 0.3, noise 0.5 per image (docs/BENCHMARK.md);
// the targets are 88 %, 0.3 and 1.0.
TEST(SegCompAbw, LeaveOneImageOutMeetsTheTargets) {
  PLANEGRIP_REQUIRE_DATA("segcomp-abw/abw.test.9.range");
  std::vector<std::vector<AbwTotals>> grid;  // per grid point, per image
  for (int cell : {7, 8}) {
    for (double tolerance_deg : {15.0, 20.0, 25.0}) {
      for (int noise_cells : {5, 6, 8}) {
        for (double sigmas : {2.5, 3.0}) {
          PlaneDetectorConfig config = DetectorPreset("segcomp-abw");
          config.cell_size_px = cell;
          config.normal_tolerance_rad = tolerance_deg * kDeg;
          config.max_noise_cells = noise_cells;
          config.pixel_distance_sigmas = sigmas;
          grid.push_back(ScoreEachTuningImage(config));
          ASSERT_EQ(grid.back().size(), 10u);
        }
      }
    }
  }
  AbwTotals left_out;
  for (size_t image = 0; image < 10; ++image) {
    size_t best = 0;
    std::array<double, 3> best_key{};
    for (size_t p = 0; p < grid.size(); ++p) {
      std::array<double, 3> key{0.0, 0.0, 0.0};  // -correct, over + under, noise on the others
      for (size_t other = 0; other < 10; ++other) {
        if (other == image) continue;
        key[0] -= grid[p][other].correct;
        key[1] += grid[p][other].over_under;
        key[2] += grid[p][other].noise;
      }
      if (p == 0 || key < best_key) best = p, best_key = key;
    }
    const AbwTotals& s = grid[best][image];
    left_out.truth += s.truth, left_out.correct += s.correct;
    left_out.over_under += s.over_under, left_out.noise += s.noise;
  }
  EXPECT_GE(left_out.correct / left_out.truth, 0.88);
  EXPECT_LE(left_out.over_under / 10.0, 0.3);
  EXPECT_LE(left_out.noise / 10.0, 1.0);
}

// The preset's neighbour in the cross-validation grid, planes of more than 5 cells kept
// rather than more than 6, once kept a 6-cell plane of image 1 whose 232 pixels are lines
// scattered inside face 24 (18 % of them off its edge), an over-segmentation that cost the
// leave-one-out estimate (docs/BENCHMARK.md). Dropping planes of cells whose pixels are
// nearly all on their edge makes the two settings score alike.
TEST(SegCompAbw, ScatteredPlanesOfCellsAreDroppedSoTheNoiseLimitsNeighbourScoresAlike) {
  PLANEGRIP_REQUIRE_DATA("segcomp-abw/abw.test.1.range");
  PlaneDetectorConfig five_cells = DetectorPreset("segcomp-abw");
  five_cells.max_noise_cells = 5;
  const AbwTotals preset = ScoreTuningImages(DetectorPreset("segcomp-abw"));
  const AbwTotals five = ScoreTuningImages(five_cells);
  ASSERT_EQ(five.images, 10);
  EXPECT_EQ(five.correct, preset.correct);
  EXPECT_EQ(five.over_under, preset.over_under);
  EXPECT_EQ(five.noise, preset.noise);
}

// The edge pixels of ABW's planes (mixed where two surfaces meet, and taken by growing within
// the noise) tilt the planes fitted to them: leaving them out of the fit lowers the mean
// orientation error (1.40 deg with them, 1.26 without: docs/BENCHMARK.md).
TEST(SegCompAbw, FittingPlanesOffTheirEdgesLowersTheOrientationError) {
  PLANEGRIP_REQUIRE_DATA("segcomp-abw/abw.test.0.range");
  PlaneDetectorConfig all_pixels = DetectorPreset("segcomp-abw");
  all_pixels.fit_interior_pixels = false;
  const AbwTotals interior = ScoreTuningImages(DetectorPreset("segcomp-abw"));
  const AbwTotals all = ScoreTuningImages(all_pixels);
  ASSERT_EQ(interior.images, 10);
  EXPECT_EQ(interior.correct, all.correct);  // the labels are the same
  // Measured: 1.27 deg against 1.33 (before the contest measured against planes fitted to
  // their interior pixels, 1.26 against 1.40).
  EXPECT_LT(interior.orientation_rad / interior.images,
            all.orientation_rad / all.images - 0.04 * kDeg);
}

// ABW's thin chamfers and faces seen at grazing angles hold few whole cells: the pixel
// stages (growing, leftover planes) find what the cells alone miss. Measured: 171 of the 192
// regions with them, 148 without (docs/BENCHMARK.md). The 15 asked for is the 23 less 8
// regions of room, as much as the spread of the one-setting-at-a-time sweep there (a
// region is 0.5 %).
TEST(SegCompAbw, PixelStagesFindFacesTheCellsMiss) {
  PLANEGRIP_REQUIRE_DATA("segcomp-abw/abw.test.0.range");
  PlaneDetectorConfig cells_only = DetectorPreset("segcomp-abw");
  cells_only.grow_pixels = false;
  cells_only.leftover_min_pixels = 0;
  const AbwTotals with = ScoreTuningImages(DetectorPreset("segcomp-abw"));
  const AbwTotals without = ScoreTuningImages(cells_only);
  ASSERT_EQ(with.images, 10);
  EXPECT_GE(with.correct, without.correct + 15);
}

// Planes whose pixels meet and that are plainly one plane (normals within half the
// tolerance, each centroid within half the merge distance of the other's plane) are merged,
// wherever they met: in the cells, in growing, in the leftover planes or in the boundary
// contest.
// Planes whose pixels come within two pixels of each other (where a neck of a third plane's
// pixels, or of none, can split a face) are never plainly one plane.
TEST(SegCompAbw, NoTwoNearPlanesArePlainlyOne) {
  PLANEGRIP_REQUIRE_DATA("segcomp-abw/abw.test.0.range");
  const PlaneDetectorConfig config = DetectorPreset("segcomp-abw");
  PlaneDetector dut(config);
  PlaneDetection d;
  for (int n = 0; n < 10; ++n) {
    const std::string base = testing::DataFile("segcomp-abw/abw.test." + std::to_string(n));
    const sensor::OrganizedCloud cloud = io::ReadSegCompRange(base + ".range");
    dut.Detect(cloud, &d);
    std::set<std::pair<int, int>> meeting;
    for (int v = 0; v < d.height; ++v) {
      for (int u = 0; u < d.width; ++u) {
        const size_t i = static_cast<size_t>(v) * d.width + u;
        const int here = d.labels[i];
        if (here == 0) continue;
        for (int y = v; y <= std::min(d.height - 1, v + 2); ++y) {
          for (int x = std::max(0, u - 2); x <= std::min(d.width - 1, u + 2); ++x) {
            const int other = d.labels[static_cast<size_t>(y) * d.width + x];
            if (other > 0 && other != here) {
              meeting.insert({std::min(here, other), std::max(here, other)});
            }
          }
        }
      }
    }
    ASSERT_FALSE(meeting.empty());
    for (const auto& [a, b] : meeting) {
      const DetectedPlane& pa = d.planes[a - 1];
      const DetectedPlane& pb = d.planes[b - 1];
      const double sigma =
          config.noise.Sigma(std::max(std::abs(pa.centroid_m.z() - cloud.viewpoint_m.z()),
                                      std::abs(pb.centroid_m.z() - cloud.viewpoint_m.z())));
      const double limit =
          config.merge_distance_sigmas * std::min(sigma, std::max(pa.rms_m, pb.rms_m));
      const bool parallel =
          pa.plane.normal.dot(pb.plane.normal) > std::cos(0.5 * config.normal_tolerance_rad);
      const bool close = std::abs(pa.plane.SignedDistance(pb.centroid_m)) < 0.5 * limit &&
                         std::abs(pb.plane.SignedDistance(pa.centroid_m)) < 0.5 * limit;
      EXPECT_FALSE(parallel && close) << "image " << n << ": planes " << a << " and " << b;
    }
  }
}

}  // namespace
}  // namespace planegrip::perception
