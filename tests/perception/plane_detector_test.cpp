#include "planegrip/perception/plane_detector.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <limits>
#include <map>
#include <new>
#include <random>

#include "planegrip/core/error.hpp"
#include "support/synthetic_scene.hpp"

// Counts heap allocations while enabled, to check that a warmed-up detector allocates nothing.
// AddressSanitizer replaces the allocator itself, so there the count (and its test) is off.
#if defined(__SANITIZE_ADDRESS__)
#define PLANEGRIP_COUNT_ALLOCATIONS 0
#else
#define PLANEGRIP_COUNT_ALLOCATIONS 1
#endif
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace
#if PLANEGRIP_COUNT_ALLOCATIONS
// GCC cannot see that these replace the global operators as a pair.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif

namespace planegrip::perception {
namespace {

using testing::Box;
using testing::Scene;

constexpr double kDeg = M_PI / 180.0;

sensor::PinholeCamera PicoFlex() { return sensor::CameraFromFov(224, 171, 60 * kDeg, 45 * kDeg); }

sensor::OrganizedCloud Cloud(const sensor::DepthImage& depth, const sensor::PinholeCamera& cam) {
  sensor::OrganizedCloud cloud;
  sensor::BackProject(depth, cam, 0.001, &cloud);
  return cloud;
}

// The paper's box seen from its observation position Q, high enough to see its top too.
Scene BoxScene() {
  Scene scene;
  scene.boxes.push_back(Box{{0.5725, 0.0, 0.075}, {0.205, 0.270, 0.150}, 0.0});
  scene.X_WC = testing::LookingForward({0.20, 0.35, 0.45}, 35 * kDeg, -35 * kDeg);
  return scene;
}

// The detected plane closest (in normal and offset) to a true plane of W, or nullptr.
const DetectedPlane* FindPlane(const PlaneDetection& detection, const Eigen::Isometry3d& X_WC,
                               const Eigen::Vector3d& n_W, double d_W) {
  const auto [n_C, d_C] = testing::PlaneInCamera(X_WC, n_W, d_W);
  const DetectedPlane* best = nullptr;
  double best_score = std::numeric_limits<double>::infinity();
  for (const DetectedPlane& p : detection.planes) {
    const double score = (1.0 - p.plane.normal.dot(n_C)) * 100.0 + std::abs(p.plane.offset_m - d_C);
    if (score < best_score) best_score = score, best = &p;
  }
  return best;
}

void ExpectPlane(const PlaneDetection& detection, const Eigen::Isometry3d& X_WC,
                 const Eigen::Vector3d& n_W, double d_W, double angle_tol_deg, double offset_tol_m,
                 const char* name) {
  const auto [n_C, d_C] = testing::PlaneInCamera(X_WC, n_W, d_W);
  const DetectedPlane* p = FindPlane(detection, X_WC, n_W, d_W);
  ASSERT_NE(p, nullptr) << name;
  EXPECT_LT(std::acos(std::min(1.0, p->plane.normal.dot(n_C))) / kDeg, angle_tol_deg) << name;
  EXPECT_NEAR(p->plane.offset_m, d_C, offset_tol_m) << name;
}

TEST(PlaneDetectorConfig, DefaultsAreThePapers) {
  const PlaneDetectorConfig dut;
  EXPECT_EQ(dut.cell_size_px, 5);
  EXPECT_NEAR(dut.normal_tolerance_rad, 10 * kDeg, 1e-12);
  EXPECT_EQ(dut.max_noise_cells, 10);
}

TEST(PlaneDetectorConfig, InvalidFieldsAreRejectedByName) {
  PlaneDetectorConfig config;
  config.cell_size_px = 1;
  try {
    PlaneDetector dut(config);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cell_size_px"), std::string::npos);
  }
  config = {};
  config.noise = {0.0, 0.0, 0.0};
  EXPECT_THROW(PlaneDetector{config}, InputError);
  config = {};
  config.normal_tolerance_rad = 2.0;
  EXPECT_THROW(PlaneDetector{config}, InputError);
  config = {};
  config.leftover_min_pixels = 10;  // below the 5 x 5 seed window
  try {
    PlaneDetector dut(config);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("leftover_min_pixels"), std::string::npos);
  }
  for (const auto& [field, bad] : std::vector<std::pair<std::string, double>>{
           {"split_gain", 1.0}, {"split_gain", 0.0}, {"split_rms_sigmas", 0.0}}) {
    config = {};
    (field == "split_gain" ? config.split_gain : config.split_rms_sigmas) = bad;
    try {
      PlaneDetector dut(config);
      FAIL() << "expected InputError for " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(DetectorPreset("nonsense"), InputError);
}

TEST(PlaneDetector, OnePlaneFillingTheViewIsOnePlaneWithItsAreaAndExtent) {
  // A wall 1.2 m ahead, facing the camera, filling the view.
  const sensor::PinholeCamera camera = PicoFlex();
  sensor::DepthImage depth{camera.width_px, camera.height_px,
                           std::vector<uint16_t>(224 * 171, 1200)};
  const sensor::OrganizedCloud cloud = Cloud(depth, camera);
  PlaneDetector dut(PlaneDetectorConfig{});
  PlaneDetection result;
  dut.Detect(cloud, &result);
  ASSERT_EQ(result.status, DetectionStatus::kOk);
  ASSERT_EQ(result.planes.size(), 1u);
  const DetectedPlane& p = result.planes[0];
  EXPECT_NEAR(p.plane.normal.z(), -1.0, 1e-6);  // towards the camera
  EXPECT_NEAR(p.plane.offset_m, 1.2, 1e-6);
  EXPECT_EQ(p.pixels, 224 * 171);
  const double width = 223 * 1.2 / camera.fx_px, height = 170 * 1.2 / camera.fy_px;
  EXPECT_NEAR(p.area_m2, (224 * 1.2 / camera.fx_px) * (171 * 1.2 / camera.fy_px), 0.02 * p.area_m2);
  EXPECT_NEAR(p.extent.size.x(), width, 1e-3);
  EXPECT_NEAR(p.extent.size.y(), height, 1e-3);
  EXPECT_EQ(p.hull_size, 4);
  for (uint16_t label : result.labels) ASSERT_EQ(label, 1);
}

TEST(PlaneDetector, AllInvalidImageGivesNoPlanesAndNoCrash) {
  const sensor::PinholeCamera camera = PicoFlex();
  sensor::DepthImage depth{224, 171, std::vector<uint16_t>(224 * 171, 0)};
  PlaneDetector dut(PlaneDetectorConfig{});
  PlaneDetection result;
  dut.Detect(Cloud(depth, camera), &result);
  EXPECT_EQ(result.status, DetectionStatus::kNoValidPoints);
  EXPECT_TRUE(result.planes.empty());
  EXPECT_EQ(result.labels.size(), 224u * 171u);
  for (uint16_t label : result.labels) ASSERT_EQ(label, 0);
  // And an empty cloud.
  dut.Detect(sensor::OrganizedCloud{}, &result);
  EXPECT_EQ(result.status, DetectionStatus::kNoValidPoints);
}

TEST(PlaneDetector, DegenerateCellsGiveNoPlanesAndNoNans) {
  // An organized cloud from a file may hold anything: every point the same (every cell's
  // scatter zero), or every row of points on one line (rank one). No cell has a normal.
  sensor::OrganizedCloud cloud;
  cloud.Resize(64, 48);
  for (const bool collinear : {false, true}) {
    for (size_t i = 0; i < cloud.size(); ++i) {
      cloud.x[i] = collinear ? 0.001f * static_cast<float>(i % 64) : 0.1f;
      cloud.y[i] = 0.0f;
      cloud.z[i] = 1.0f;
    }
    for (const char* preset : {"paper", "kinect", "segcomp-abw"}) {
      PlaneDetector dut(DetectorPreset(preset));
      PlaneDetection result;
      dut.Detect(cloud, &result);
      EXPECT_EQ(result.planar_cells, 0) << preset << (collinear ? ", collinear" : ", one point");
      EXPECT_TRUE(result.planes.empty()) << preset;
      EXPECT_EQ(result.status, DetectionStatus::kNoPlanes) << preset;
    }
  }
}

TEST(PlaneDetector, MismatchedCloudArraysAreRejected) {
  sensor::OrganizedCloud cloud;
  cloud.Resize(10, 10);
  cloud.z.pop_back();
  PlaneDetector dut(PlaneDetectorConfig{});
  PlaneDetection result;
  EXPECT_THROW(dut.Detect(cloud, &result), InputError);
}

TEST(PlaneDetector, FindsTheFloorAndThreeFacesOfTheBox) {
  const Scene scene = BoxScene();
  const sensor::PinholeCamera camera = PicoFlex();
  PlaneDetector dut(DetectorPreset("paper"));
  PlaneDetection result;
  dut.Detect(Cloud(testing::RenderDepth(scene, camera), camera), &result);
  ASSERT_EQ(result.status, DetectionStatus::kOk);
  ExpectPlane(result, scene.X_WC, {0, 0, 1}, 0.0, 0.5, 0.003, "floor");
  ExpectPlane(result, scene.X_WC, {0, 0, 1}, -0.150, 0.5, 0.003, "top");
  ExpectPlane(result, scene.X_WC, {-1, 0, 0}, 0.470, 0.5, 0.003, "front");
  ExpectPlane(result, scene.X_WC, {0, 1, 0}, -0.135, 0.5, 0.003, "left");
  for (const DetectedPlane& p : result.planes) {
    EXPECT_LT(p.plane.normal.dot(p.centroid_m), 0.0) << "normal must face the sensor";
    EXPECT_GT(p.plane.offset_m, 0.0);
  }
}

TEST(PlaneDetector, NoisyTimeOfFlightFrameStillGivesTheFacesWithinTolerance) {
  const Scene scene = BoxScene();
  const sensor::PinholeCamera camera = PicoFlex();
  PlaneDetector dut(DetectorPreset("paper"));
  PlaneDetection result;
  // About 1 % of the distance at 0.5 m.
  dut.Detect(Cloud(testing::RenderDepth(scene, camera, 0.005, 7), camera), &result);
  ASSERT_EQ(result.status, DetectionStatus::kOk);
  ExpectPlane(result, scene.X_WC, {0, 0, 1}, 0.0, 1.5, 0.005, "floor");
  ExpectPlane(result, scene.X_WC, {-1, 0, 0}, 0.470, 3.0, 0.006, "front");
  ExpectPlane(result, scene.X_WC, {0, 1, 0}, -0.135, 3.0, 0.006, "left");
}

// Two faces meeting in a crease 36 deg apart (a decagon's sides, as two boxes turned +-18
// deg), 0.5 m away at 1 % noise: the paper's 5-px cells have normals too noisy to keep them
// apart, and one region grows over both. The crease split cuts it along the crease.
std::vector<Eigen::Vector3d> UprightNormals(const PlaneDetection& d,
                                            const Eigen::Isometry3d& X_WC) {
  std::vector<Eigen::Vector3d> upright;
  for (const DetectedPlane& p : d.planes) {
    const Eigen::Vector3d n = X_WC.linear() * p.plane.normal;
    if (std::abs(n.z()) < 0.3) upright.push_back(n);
  }
  return upright;
}

TEST(PlaneDetector, FacesMeetingInACreaseOf36DegAreCutApart) {
  Scene scene;
  // Each box's front face 80 mm wide, the two meeting at y = 0, x = 0.5.
  const double half = 18.0 * kDeg;
  for (const double sign : {1.0, -1.0}) {
    const Eigen::Vector3d front_middle(0.5 + 0.04 * std::sin(half), sign * 0.04 * std::cos(half),
                                       0.075);
    const Eigen::Vector3d inward(std::cos(half), -sign * std::sin(half), 0.0);
    scene.boxes.push_back(Box{front_middle + 0.1 * inward, {0.2, 0.08, 0.15}, -sign * half});
  }
  scene.X_WC = testing::LookingForward({0.0, 0.0, 0.2}, -10 * kDeg, 0.0);
  const sensor::PinholeCamera camera = PicoFlex();
  const sensor::OrganizedCloud cloud = Cloud(testing::RenderDepth(scene, camera, 0.005, 3), camera);
  PlaneDetectorConfig config = DetectorPreset("paper");
  ASSERT_TRUE(config.split_creases);
  PlaneDetection split, merged;
  PlaneDetector(config).Detect(cloud, &split);
  config.split_creases = false;
  PlaneDetector(config).Detect(cloud, &merged);
  // Without the split one upright plane spans both faces; with it, one on each, their
  // normals about 36 deg apart (34 here: small faces' normals at 1 % noise).
  EXPECT_EQ(UprightNormals(merged, scene.X_WC).size(), 1u);
  const std::vector<Eigen::Vector3d> faces = UprightNormals(split, scene.X_WC);
  ASSERT_EQ(faces.size(), 2u);
  EXPECT_NEAR(std::acos(faces[0].dot(faces[1])) / kDeg, 36.0, 8.0);
  for (const Eigen::Vector3d& n : faces) EXPECT_LT(n.x(), -0.9);  // both towards the camera
  // The box's flat faces are never cut (the paper's box seen from Q, at 1 % noise).
  const Scene box = BoxScene();
  PlaneDetection flat, flat_unsplit;
  const sensor::OrganizedCloud box_cloud =
      Cloud(testing::RenderDepth(box, camera, 0.005, 7), camera);
  PlaneDetector(DetectorPreset("paper")).Detect(box_cloud, &flat);
  PlaneDetector(config).Detect(box_cloud, &flat_unsplit);
  EXPECT_EQ(flat.planes.size(), flat_unsplit.planes.size());
}

TEST(PlaneDetector, ParallelOffsetFacesStayApart) {
  // A flat 4 cm slab on the floor, seen from above at a slant: its top and the floor are
  // parallel and touch in the image along the slab's far edge only by a small step.
  Scene scene;
  scene.boxes.push_back(Box{{1.0, 0.0, 0.02}, {0.5, 0.6, 0.04}, 0.0});
  scene.X_WC = testing::LookingForward({0.0, 0.0, 0.8}, 35 * kDeg);
  const sensor::PinholeCamera camera = PicoFlex();
  PlaneDetector dut(DetectorPreset("paper"));
  PlaneDetection result;
  dut.Detect(Cloud(testing::RenderDepth(scene, camera), camera), &result);
  const DetectedPlane* floor = FindPlane(result, scene.X_WC, {0, 0, 1}, 0.0);
  const DetectedPlane* top = FindPlane(result, scene.X_WC, {0, 0, 1}, -0.04);
  ASSERT_NE(floor, nullptr);
  ASSERT_NE(top, nullptr);
  EXPECT_NE(floor, top);
  EXPECT_NEAR(top->plane.offset_m, floor->plane.offset_m - 0.04, 0.002);
}

TEST(PlaneDetector, AFaceSplitByAScanGapIsStillOnePlane) {
  // A tilted wall crossed by a 3-pixel band without data: growing cannot cross the band,
  // the final coplanarity merge must join the two halves.
  Scene scene;
  scene.floor = false;
  scene.boxes.push_back(Box{{1.5, 0.0, 0.0}, {0.1, 4.0, 4.0}, 0.3});
  scene.X_WC = testing::LookingForward({0.0, 0.0, 0.0}, 0.0);
  const sensor::PinholeCamera camera = PicoFlex();
  sensor::DepthImage depth = testing::RenderDepth(scene, camera);
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 101; u < 104; ++u) depth.data[v * depth.width + u] = 0;
  }
  PlaneDetector dut(DetectorPreset("paper"));
  PlaneDetection result;
  dut.Detect(Cloud(depth, camera), &result);
  ASSERT_EQ(result.planes.size(), 1u);
  EXPECT_GT(result.planes[0].pixels, 0.95 * (224 - 3) * 171);
  for (int v = 0; v < depth.height; ++v) {  // both halves carry the one label
    ASSERT_EQ(result.labels[v * depth.width + 50], 1);
    ASSERT_EQ(result.labels[v * depth.width + 180], 1);
  }
}

// The pixels of the true surfaces not labelled with their surface's best-matching plane, and
// how many of those lie farther than `radius_px` (in x and y) from every pixel of another
// surface: mislabels away from the true edges.
struct Mislabels {
  long all = 0, away_from_edges = 0;
};
Mislabels CountMislabels(const std::vector<int>& truth, const std::vector<uint16_t>& labels,
                         int width, int radius_px) {
  std::map<std::pair<int, int>, int> overlap;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] > 0) ++overlap[{truth[i], labels[i]}];
  }
  std::map<int, std::pair<int, int>> best;  // surface: (count, label)
  for (const auto& [key, count] : overlap) {
    if (key.second > 0 && count > best[key.first].first) best[key.first] = {count, key.second};
  }
  const int height = static_cast<int>(truth.size()) / width;
  Mislabels m;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const int t = truth[static_cast<size_t>(v) * width + u];
      if (t <= 0 || labels[static_cast<size_t>(v) * width + u] == best[t].second) continue;
      ++m.all;
      bool near_edge = false;
      for (int y = std::max(0, v - radius_px); y <= std::min(height - 1, v + radius_px); ++y) {
        for (int x = std::max(0, u - radius_px); x <= std::min(width - 1, u + radius_px); ++x) {
          near_edge = near_edge || truth[static_cast<size_t>(y) * width + x] != t;
        }
      }
      m.away_from_edges += !near_edge;
    }
  }
  return m;
}

TEST(PlaneDetector, BoundaryPixelsFollowTheObjectNotTheCellGrid) {
  Scene scene = BoxScene();
  scene.boxes[0].yaw_rad = 0.3;  // edges not aligned with anything
  const sensor::PinholeCamera camera = PicoFlex();
  const sensor::OrganizedCloud cloud = Cloud(testing::RenderDepth(scene, camera), camera);
  const std::vector<int> truth = testing::RenderSurfaces(scene, camera);

  const auto mislabels = [&](bool refine) {
    PlaneDetectorConfig config = DetectorPreset("paper");
    config.refine_boundaries = refine;
    PlaneDetection result;
    PlaneDetector(config).Detect(cloud, &result);
    return CountMislabels(truth, result.labels, camera.width_px, 1);
  };
  // A pixel can be wrong only where it may see two surfaces: within a pixel of a true edge.
  // The cells alone get whole stretches of a cell wrong (half a cell each side of an edge
  // that crosses the grid), so this can fail.
  const Mislabels cells_only = mislabels(false), refined = mislabels(true);
  EXPECT_GT(cells_only.away_from_edges, 100);  // measured: 831 of 1566
  EXPECT_EQ(refined.away_from_edges, 0);
  EXPECT_LT(refined.all, cells_only.all);
}

// A low-noise structured-light sensor (like SegComp ABW's) with the paper's cells.
PlaneDetectorConfig LowNoise(bool pixel_stages) {
  PlaneDetectorConfig config = DetectorPreset("paper");
  config.noise = {0.0005, 0.0, 0.0};
  config.grow_pixels = pixel_stages;
  config.leftover_min_pixels = pixel_stages ? 40 : 0;
  return config;
}

// For each true surface of at most max_pixels pixels, the largest share of it that one
// plane holds, counted only for planes that lie mostly (90 %) on that surface.
std::vector<double> SmallSurfacesFound(const std::vector<int>& truth, const PlaneDetection& result,
                                       int max_pixels) {
  std::map<int, int> surface_pixels, plane_pixels;
  std::map<std::pair<int, int>, int> overlap;
  for (size_t i = 0; i < truth.size(); ++i) {
    ++surface_pixels[truth[i]];
    ++plane_pixels[result.labels[i]];
    ++overlap[{truth[i], result.labels[i]}];
  }
  std::vector<double> found;
  for (const auto& [surface, pixels] : surface_pixels) {
    if (surface <= 0 || pixels > max_pixels) continue;
    double best = 0.0;
    for (const auto& [key, count] : overlap) {
      if (key.first != surface || key.second == 0) continue;
      if (count >= 0.9 * plane_pixels[key.second]) {
        best = std::max(best, static_cast<double>(count) / pixels);
      }
    }
    found.push_back(best);
  }
  return found;
}

TEST(PlaneDetector, PixelStagesFindFacesTooSmallForTheCells) {
  // A 5 cm cube beside the box: its three visible faces hold 110 to 230 pixels, fewer than
  // the paper's eleven 5-px cells each.
  Scene scene;
  scene.boxes.push_back(Box{{0.5725, 0.0, 0.075}, {0.205, 0.270, 0.150}, 0.0});
  scene.boxes.push_back(Box{{0.40, -0.2, 0.025}, {0.05, 0.05, 0.05}, 0.6});
  scene.X_WC = testing::LookingForward({0.0, 0.0, 0.45}, 35 * kDeg, 0.0);
  const sensor::PinholeCamera camera = PicoFlex();
  const sensor::OrganizedCloud cloud = Cloud(testing::RenderDepth(scene, camera), camera);
  const std::vector<int> truth = testing::RenderSurfaces(scene, camera);
  PlaneDetection result;
  PlaneDetector(LowNoise(false)).Detect(cloud, &result);
  const std::vector<double> by_cells = SmallSurfacesFound(truth, result, 1000);
  ASSERT_EQ(by_cells.size(), 3u);
  for (double share : by_cells) EXPECT_LT(share, 0.5);
  PlaneDetector(LowNoise(true)).Detect(cloud, &result);
  for (double share : SmallSurfacesFound(truth, result, 1000)) EXPECT_GT(share, 0.9);
  // 230 pixels of 3.5 mm at 0.7 m: within 2 deg and 4 mm.
  ExpectPlane(result, scene.X_WC, {0, 0, 1}, -0.05, 2.0, 0.004, "cube top");
  // Labels and plane list still agree, largest first.
  std::vector<int> counts(result.planes.size() + 1, 0);
  for (uint16_t label : result.labels) ++counts[label];
  for (size_t k = 0; k < result.planes.size(); ++k) {
    EXPECT_EQ(counts[k + 1], result.planes[k].pixels);
    if (k > 0) {
      EXPECT_GE(result.planes[k - 1].pixels, 0.9 * result.planes[k].pixels);
    }
  }
}

TEST(PlaneDetector, PixelStagesKeepTheCreasesBetweenFaces) {
  // Growing and the boundary contest move pixels between faces: each crease must stay where
  // the faces meet.
  Scene scene = BoxScene();
  scene.boxes[0].yaw_rad = 0.3;
  const sensor::PinholeCamera camera = PicoFlex();
  const sensor::OrganizedCloud cloud = Cloud(testing::RenderDepth(scene, camera), camera);
  const std::vector<int> truth = testing::RenderSurfaces(scene, camera);
  const auto mislabels = [&](bool pixel_stages, int radius_px) {
    PlaneDetection result;
    PlaneDetector(LowNoise(pixel_stages)).Detect(cloud, &result);
    return CountMislabels(truth, result.labels, camera.width_px, radius_px);
  };
  // The pixel stages may not do worse than the cells alone: no more pixels wrong, and no
  // more wrong away from the true edges (measured: 44 against 69; 2 against 5 farther than a
  // pixel from an edge, 1 against 1 farther than two).
  for (int radius_px : {1, 2}) {
    SCOPED_TRACE(radius_px);
    const Mislabels cells = mislabels(false, radius_px), grown = mislabels(true, radius_px);
    EXPECT_LE(grown.all, cells.all);
    EXPECT_LE(grown.away_from_edges, cells.away_from_edges);
  }
}

// A wall at 1 m over the left half of a pico frame (so the cells find a plane), and a 16 x 16
// pixel patch at 0.7 m on the right, too small for the cells (at most 9 of the paper's
// 5-px cells): the patch's pixels lie on a plane tilted by tilt_deg about the image's
// vertical axis, each alternately offset by +-offset_m along the ray (a checkerboard: RMS
// offset_m about the plane, exactly). Everything else is invalid, and so are gap_px columns
// through the patch's middle (from u = 180), which split it in two. A half_px of 15 makes the
// patch 29 x 29 pixels, large enough for the cells.
sensor::OrganizedCloud WallAndPatch(double tilt_deg, double offset_m, int gap_px = 0,
                                    int half_px = 8) {
  const sensor::PinholeCamera camera = PicoFlex();
  sensor::OrganizedCloud cloud;
  cloud.Resize(camera.width_px, camera.height_px);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Eigen::Vector3d normal(std::sin(tilt_deg * kDeg), 0.0, -std::cos(tilt_deg * kDeg));
  const Eigen::Vector3d centre(0.25, 0.0, 0.7);
  for (int v = 0; v < camera.height_px; ++v) {
    for (int u = 0; u < camera.width_px; ++u) {
      const size_t i = static_cast<size_t>(v) * camera.width_px + u;
      const Eigen::Vector3d ray((u - camera.cx_px) / camera.fx_px,
                                (v - camera.cy_px) / camera.fy_px, 1.0);
      double depth = std::numeric_limits<double>::quiet_NaN();
      if (u < camera.width_px / 2) {
        depth = 1.0;
      } else if (std::abs(u - 180) < half_px && std::abs(v - 85) < half_px &&
                 (u < 180 || u >= 180 + gap_px)) {
        const double t = normal.dot(centre) / normal.dot(ray);  // on the patch's plane
        const double sign = (u + v) % 2 == 0 ? 1.0 : -1.0;
        depth = t * ray.z() + sign * offset_m / std::abs(normal.dot(ray.normalized()));
      }
      const bool valid = depth == depth;
      cloud.x[i] = valid ? static_cast<float>(ray.x() * depth) : nan;
      cloud.y[i] = valid ? static_cast<float>(ray.y() * depth) : nan;
      cloud.z[i] = valid ? static_cast<float>(depth) : nan;
    }
  }
  return cloud;
}

// How many planes `config` finds on the patch of `cloud` (a WallAndPatch): the wall is on
// the image's left half, the patch on its right.
int PlanesOnPatch(const PlaneDetectorConfig& config, const sensor::OrganizedCloud& cloud) {
  PlaneDetection result;
  PlaneDetector(config).Detect(cloud, &result);
  EXPECT_GE(result.planes.size(), 1u);  // the wall
  int patch = 0;
  for (const DetectedPlane& p : result.planes) patch += p.centroid_m.x() > 0.0;
  return patch;
}

// How many planes the pixel stages find on the patch of WallAndPatch (sigma 0.5 mm). A patch
// seen at more than 80 deg is cut at every pixel by the depth-jump test unless
// depth_jump_ratio is raised.
int PatchPlanes(double tilt_deg, double offset_m, double depth_jump_ratio = 0.05, int gap_px = 0) {
  PlaneDetectorConfig config = LowNoise(true);
  config.depth_jump_ratio = depth_jump_ratio;
  return PlanesOnPatch(config, WallAndPatch(tilt_deg, offset_m, gap_px));
}

TEST(PlaneDetector, LeftoverPlanesMustFitTheirPixelsWithinTheNoise) {
  // Offsets of +-0.3 mm (0.6 sigma) are a plane; +-0.7 mm (1.4 sigma, RMS above the limit of
  // 1.2 sigma, but inside the +-3 sigma band that grows it) are not a surface.
  EXPECT_EQ(PatchPlanes(0.0, 0.0003), 1);
  EXPECT_EQ(PatchPlanes(0.0, 0.0007), 0);
}

TEST(PlaneDetector, LeftoverPlanesSeenNearlyEdgeOnMustFitFarBetterThanTheNoise) {
  // The ray to the patch is 19.3 deg off the optical axis, towards the tilt: a tilt of 50 deg
  // puts the patch's normal 69.3 deg from the ray (|cos| 0.35), 59 deg 78.3 deg (0.20, below
  // 0.25: nearly edge-on). Offsets of 0.2 sigma and 0.8 sigma.
  EXPECT_EQ(PatchPlanes(50.0, 0.0001), 1);
  EXPECT_EQ(PatchPlanes(50.0, 0.0004), 1);  // within 1.2 sigma
  EXPECT_EQ(PatchPlanes(59.0, 0.0001), 1);  // within 0.6 sigma
  EXPECT_EQ(PatchPlanes(59.0, 0.0004), 0);  // not
}

TEST(PlaneDetector, LeftoverPlanesSeenEdgeOnAreDropped) {
  // 84 deg from the ray (|cos| 0.10) is kept, 89 deg (0.017, below 0.05) is not, however well
  // the pixels fit: a line of pixels fits such a plane too.
  EXPECT_EQ(PatchPlanes(64.7, 0.0001, 1.0), 1);
  EXPECT_EQ(PatchPlanes(69.7, 0.0001, 1.0), 0);
}

// How many planes the cells alone find on a 29 x 29 pixel patch of WallAndPatch (depth
// jumps allowed, so that a patch seen at 85 deg is not cut at every pixel).
int CellPatchPlanes(double tilt_deg, double offset_m) {
  PlaneDetectorConfig config = LowNoise(false);  // sigma 0.5 mm, no pixel stages
  config.depth_jump_ratio = 1.0;
  return PlanesOnPatch(config, WallAndPatch(tilt_deg, offset_m, 0, 15));
}

TEST(PlaneDetector, CellPlanesSeenEdgeOnMustFitWithinTheNoise) {
  // The veil of mixed pixels along a depth step is what this stands for: cells planar within
  // the noise (offsets of 1.4 sigma), on a plane whose normal is 85 deg from the ray (|cos|
  // 0.09, below 0.12). At 75 deg the same cells are a plane, and so they are at 85 deg when
  // they fit within the noise (0.6 sigma).
  EXPECT_EQ(CellPatchPlanes(65.7, 0.0007), 0);
  EXPECT_EQ(CellPatchPlanes(55.7, 0.0007), 1);
  EXPECT_EQ(CellPatchPlanes(65.7, 0.0003), 1);
}

TEST(PlaneDetector, PiecesOfAPlaneWithinTwoPixelsAreOnePlane) {
  // The patch's halves, each too small for the cells, grow into two leftover planes that an
  // invalid column keeps apart. Pixels two apart (a gap of one) are near enough to be
  // merged, three apart are not.
  EXPECT_EQ(PatchPlanes(20.0, 0.0001, 0.05, 1), 1);
  EXPECT_EQ(PatchPlanes(20.0, 0.0001, 0.05, 2), 2);
}

// The 29 x 29 patch of WallAndPatch facing the camera, with its right-hand column 1 sigma
// (0.5 mm) deeper, as a mixed pixel along an edge is: the angle between the patch plane's
// normal and the true one, and that plane's RMS, with its edge pixels in the fit or not.
struct PatchFit {
  double error_deg = 90.0;
  double rms_m = 0.0;
};
PatchFit FitPatchWithADeepEdge(bool pixel_stages, bool interior) {
  sensor::OrganizedCloud cloud = WallAndPatch(0.0, 0.0, 0, 15);
  const int u = 180 + 14;
  for (int v = 85 - 14; v <= 85 + 14; ++v) {
    const size_t i = static_cast<size_t>(v) * cloud.width + u;
    const float scale = (cloud.z[i] + 0.0005f) / cloud.z[i];  // along the ray
    cloud.x[i] *= scale, cloud.y[i] *= scale, cloud.z[i] *= scale;
  }
  PlaneDetectorConfig config = LowNoise(pixel_stages);
  config.fit_interior_pixels = interior;
  PlaneDetection result;
  PlaneDetector(config).Detect(cloud, &result);
  PatchFit fit;
  for (const DetectedPlane& p : result.planes) {
    if (p.centroid_m.x() <= 0.0) continue;  // the wall
    fit.error_deg = UnorientedAngle(p.plane.normal, Eigen::Vector3d::UnitZ()) / kDeg;
    fit.rms_m = p.rms_m;
  }
  return fit;
}

TEST(PlaneDetector, FittingAPlaneOffItsEdgeLeavesOutItsMixedEdgePixels) {
  for (const bool pixel_stages : {false, true}) {
    SCOPED_TRACE(pixel_stages ? "pixel stages" : "cells");
    const PatchFit all = FitPatchWithADeepEdge(pixel_stages, false);
    const PatchFit interior = FitPatchWithADeepEdge(pixel_stages, true);
    // The deep column tilts the fit to all pixels by about 0.06 deg; off the edge, the fit is
    // exact to float rounding.
    EXPECT_GT(all.error_deg, 0.03);
    EXPECT_LT(interior.error_deg, 0.003);
    // The RMS is still of all the plane's pixels: the deep column's 29 of 841 give 0.09 mm.
    EXPECT_GT(interior.rms_m, 0.00007);
    EXPECT_LT(interior.rms_m, 0.00012);
  }
}

TEST(PlaneDetector, AllocatesNothingWithThePixelStagesEither) {
  if (!PLANEGRIP_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocations are not counted under ASan";
  Scene scene = BoxScene();
  scene.boxes.push_back(Box{{0.40, -0.2, 0.025}, {0.05, 0.05, 0.05}, 0.6});
  const sensor::PinholeCamera camera = PicoFlex();
  const sensor::OrganizedCloud cloud =
      Cloud(testing::RenderDepth(scene, camera, 0.0005, 3), camera);
  PlaneDetectorConfig config = LowNoise(true);
  config.fit_interior_pixels = true;
  PlaneDetector dut(config);
  PlaneDetection result;
  dut.Detect(cloud, &result);
  dut.Detect(cloud, &result);
  g_allocations = 0;
  g_counting = true;
  dut.Detect(cloud, &result);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(result.planes.size(), 4u);
}

TEST(PlaneDetector, InvalidHolesAndNanPointsAreIgnored) {
  const Scene scene = BoxScene();
  const sensor::PinholeCamera camera = PicoFlex();
  sensor::OrganizedCloud cloud = Cloud(testing::RenderDepth(scene, camera), camera);
  std::mt19937 rng(5);
  std::bernoulli_distribution drop(0.1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (drop(rng)) cloud.x[i] = cloud.y[i] = cloud.z[i] = nan;
  }
  PlaneDetector dut(DetectorPreset("paper"));
  PlaneDetection result;
  dut.Detect(cloud, &result);
  ASSERT_EQ(result.status, DetectionStatus::kOk);
  ExpectPlane(result, scene.X_WC, {0, 0, 1}, 0.0, 0.5, 0.003, "floor");
  ExpectPlane(result, scene.X_WC, {-1, 0, 0}, 0.470, 0.5, 0.003, "front");
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.IsValid(i)) {
      ASSERT_EQ(result.labels[i], 0) << "invalid pixel labelled";
    }
  }
}

TEST(PlaneDetector, SmallPlanesAreDroppedAsNoise) {
  const Scene scene = BoxScene();
  const sensor::PinholeCamera camera = PicoFlex();
  const sensor::OrganizedCloud cloud = Cloud(testing::RenderDepth(scene, camera), camera);
  PlaneDetectorConfig config = DetectorPreset("paper");
  PlaneDetection result;
  PlaneDetector(config).Detect(cloud, &result);
  const size_t with_faces = result.planes.size();
  int smallest = std::numeric_limits<int>::max();
  for (const DetectedPlane& p : result.planes) smallest = std::min(smallest, p.cells);
  config.max_noise_cells = smallest;  // now the smallest plane is noise
  PlaneDetector(config).Detect(cloud, &result);
  EXPECT_LT(result.planes.size(), with_faces);
  for (const DetectedPlane& p : result.planes) EXPECT_GT(p.cells, smallest);
}

TEST(PlaneDetector, LabelsAndPlaneListAgree) {
  const Scene scene = BoxScene();
  const sensor::PinholeCamera camera = PicoFlex();
  PlaneDetector dut(DetectorPreset("paper"));
  PlaneDetection result;
  dut.Detect(Cloud(testing::RenderDepth(scene, camera), camera), &result);
  std::vector<int> counts(result.planes.size() + 1, 0);
  for (uint16_t label : result.labels) {
    ASSERT_LE(label, result.planes.size());
    ++counts[label];
  }
  for (size_t k = 0; k < result.planes.size(); ++k) {
    EXPECT_EQ(counts[k + 1], result.planes[k].pixels);
    if (k > 0) {  // ordered by cell pixels: final counts nearly non-increasing
      EXPECT_GE(result.planes[k - 1].pixels, 0.9 * result.planes[k].pixels);
    }
  }
}

TEST(PlaneDetector, AllocatesNothingOnceItsBuffersExist) {
  if (!PLANEGRIP_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocations are not counted under ASan";
  const Scene scene = BoxScene();
  const sensor::PinholeCamera camera = PicoFlex();
  const sensor::DepthImage depth = testing::RenderDepth(scene, camera, 0.003, 9);
  sensor::OrganizedCloud cloud;
  PlaneDetector dut(DetectorPreset("paper"));
  PlaneDetection result;
  sensor::BackProject(depth, camera, 0.001, &cloud);
  dut.Detect(cloud, &result);
  dut.Detect(cloud, &result);  // second warm-up: result buffers reach their final sizes
  g_allocations = 0;
  g_counting = true;
  sensor::BackProject(depth, camera, 0.001, &cloud);
  dut.Detect(cloud, &result);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(result.status, DetectionStatus::kOk);
}

TEST(PlaneDetector, SameInputGivesTheSameResult) {
  const Scene scene = BoxScene();
  const sensor::PinholeCamera camera = PicoFlex();
  const sensor::OrganizedCloud cloud =
      Cloud(testing::RenderDepth(scene, camera, 0.003, 11), camera);
  PlaneDetector a(DetectorPreset("paper")), b(DetectorPreset("paper"));
  PlaneDetection ra, rb;
  a.Detect(cloud, &ra);
  b.Detect(cloud, &rb);
  a.Detect(cloud, &ra);  // a reused detector too
  EXPECT_EQ(ra.labels, rb.labels);
  ASSERT_EQ(ra.planes.size(), rb.planes.size());
  for (size_t k = 0; k < ra.planes.size(); ++k) {
    EXPECT_EQ(ra.planes[k].plane.normal, rb.planes[k].plane.normal);
  }
}

}  // namespace
}  // namespace planegrip::perception

namespace planegrip::perception {
namespace {

TEST(PlaneReachesImageSides, SaysWhichBorderColumnsAPlaneHolds) {
  PlaneDetection detection;
  detection.width = 6;
  detection.height = 2;
  detection.planes.resize(2);
  detection.labels = {1, 1, 0, 0, 2, 0,   // plane 1 at the left; plane 2 one column short
                      0, 0, 0, 0, 0, 0};  // of the right border, which counts (2 px)
  const ImageSides first = PlaneReachesImageSides(detection, 0);
  EXPECT_TRUE(first.left);
  EXPECT_FALSE(first.right);
  const ImageSides second = PlaneReachesImageSides(detection, 1);
  EXPECT_FALSE(second.left);
  EXPECT_TRUE(second.right);
  detection.labels[4] = 0;
  detection.labels[9] = 2;  // column 3: inside
  EXPECT_FALSE(PlaneReachesImageSides(detection, 1).any());
  EXPECT_FALSE(PlaneReachesImageSides(detection, 5).any());  // no such plane
}

}  // namespace
}  // namespace planegrip::perception
