// The plane detector's joining and merging rules at their edges: synthetic pairs of planar
// patches just inside and just outside each angle and distance tolerance, at the cell level
// (growing and region merging) and at the final coplanarity merge. Each case sits 10 % from
// its edge, so a tolerance 10 % wider or narrower than the documented one (or a rule with the
// wrong comparison) fails a test, without the shared data.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "planegrip/perception/plane_detector.hpp"
#include "planegrip/sensor/camera_model.hpp"
#include "planegrip/sensor/organized_cloud.hpp"

namespace planegrip::perception {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kInside = 0.9, kOutside = 1.1;  // 10 % either side of an edge

// The pico's image (224 x 171, 60 x 45 deg) and the paper's 5-px cells, with a constant
// depth noise sigma so that every distance tolerance is a known number of millimetres.
sensor::PinholeCamera Pico() { return sensor::CameraFromFov(224, 171, 60 * kDeg, 45 * kDeg); }

PlaneDetectorConfig Config(double sigma_m) {
  PlaneDetectorConfig config = DetectorPreset("paper");
  config.noise = {sigma_m, 0.0, 0.0};
  return config;
}

// Two patches of the image, columns [left_u0, left_u1) and [right_u0, right_u1) over rows
// [v0, v1), every other pixel invalid. The left patch lies on the plane z = 1 m. The right
// one lies on a plane through the vertical line at x = (pivot_u - cx) / fx, z = 1 m + step_m,
// turned about that line by tilt_deg. Each pixel is moved off its plane by +-checker_m
// along the plane's normal, alternately (a checkerboard: the plane fits it exactly, with an
// RMS residual of checker_m when the patch's sides are even).
struct PatchPair {
  int left_u0 = 60, left_u1 = 95, right_u0 = 95, right_u1 = 130, v0 = 35, v1 = 135;
  double pivot_u = 94.5;  // the line between pixels 94 and 95: a cell boundary
  double step_m = 0.0, tilt_deg = 0.0, checker_m = 0.0;
};

sensor::OrganizedCloud Render(const PatchPair& pair) {
  const sensor::PinholeCamera cam = Pico();
  sensor::OrganizedCloud cloud;
  cloud.Resize(cam.width_px, cam.height_px);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const double t = pair.tilt_deg * kDeg;
  const Eigen::Vector3d left_normal(0, 0, -1), right_normal(std::sin(t), 0, -std::cos(t));
  const Eigen::Vector3d left_point(0, 0, 1);
  const Eigen::Vector3d right_point((pair.pivot_u - cam.cx_px) / cam.fx_px, 0, 1 + pair.step_m);
  for (int v = 0; v < cam.height_px; ++v) {
    for (int u = 0; u < cam.width_px; ++u) {
      const size_t i = static_cast<size_t>(v) * cam.width_px + u;
      cloud.x[i] = cloud.y[i] = cloud.z[i] = nan;
      if (v < pair.v0 || v >= pair.v1) continue;
      const bool left = u >= pair.left_u0 && u < pair.left_u1;
      const bool right = u >= pair.right_u0 && u < pair.right_u1;
      if (!left && !right) continue;
      const Eigen::Vector3d& n = left ? left_normal : right_normal;
      const Eigen::Vector3d& p = left ? left_point : right_point;
      const Eigen::Vector3d ray((u - cam.cx_px) / cam.fx_px, (v - cam.cy_px) / cam.fy_px, 1.0);
      // Depth on the plane, then along the ray by as much as moves the point checker_m
      // along the normal (the ray's z is 1, so its length in depth is the point's move).
      const double sign = (u + v) % 2 == 0 ? 1.0 : -1.0;
      const double depth = n.dot(p) / n.dot(ray) + sign * pair.checker_m / std::abs(n.dot(ray));
      cloud.x[i] = static_cast<float>(ray.x() * depth);
      cloud.y[i] = static_cast<float>(ray.y() * depth);
      cloud.z[i] = static_cast<float>(depth);
    }
  }
  return cloud;
}

int Planes(const PlaneDetectorConfig& config, const PatchPair& pair) {
  PlaneDetection result;
  PlaneDetector(config).Detect(Render(pair), &result);
  EXPECT_EQ(result.status, DetectionStatus::kOk);
  return static_cast<int>(result.planes.size());
}

// --- Cells: a cell joins a plane when its RMS distance from it is within
// merge_distance_sigmas sigma, and two adjacent regions merge when each one's boundary
// cells lie that close to the other's plane. Two parallel, noise-free patches side by side
// with a step between them: the step is both distances, and the final merge cannot join
// them (their residuals are zero). Just inside, growing joins the cells; just outside, growing
// refuses them and the region merge must too.

TEST(MergeTolerance, CellsJoinAcrossAStepJustInsideTheDistanceTolerance) {
  const PlaneDetectorConfig config = Config(0.0005);
  const double edge = config.merge_distance_sigmas * 0.0005;  // 2 mm
  PatchPair pair;
  pair.step_m = kInside * edge;
  EXPECT_EQ(Planes(config, pair), 1);
}

TEST(MergeTolerance, CellsStayApartAcrossAStepJustOutsideTheDistanceTolerance) {
  const PlaneDetectorConfig config = Config(0.0005);
  const double edge = config.merge_distance_sigmas * 0.0005;
  PatchPair pair;
  pair.step_m = kOutside * edge;
  EXPECT_EQ(Planes(config, pair), 2);
}

// A cell joins a plane when their normals agree within normal_tolerance_rad widened by three
// times the normal's noise: w = 3 sigma / sqrt(N lambda_2), N = 25 points and lambda_2 the
// cell's smaller in-plane variance. At 1 m the pico's rows are 1 / fy apart, and five rows of
// a cell have a variance of 2 spacings squared: lambda_2 = 2 / fy^2 m^2. One column of cells
// (15 of them: more than the 10 of the noise filter) beside the left patch, turned about the
// line where they meet, with sigma 2 mm: the distance tolerance (8 mm) is far from the cells'
// 13 mm * sin(22 deg) = 4.9 mm off the left plane, so the angle decides. A second region is
// not merged back, since the merge's own angle tolerance is the unwidened 10 deg.
TEST(MergeTolerance, ACellJoinsAPlaneOnlyWithinTheWidenedAngleTolerance) {
  const double sigma = 0.002;
  const PlaneDetectorConfig config = Config(sigma);
  const double fy = Pico().fy_px;
  const double widening = 3.0 * sigma / std::sqrt(25.0 * 2.0 / (fy * fy));
  const double edge = config.normal_tolerance_rad + widening;
  ASSERT_NEAR(edge / kDeg, 20.0, 0.5);  // 10 deg + 10 deg of widening
  PatchPair pair;
  pair.right_u1 = 100;  // one column of cells
  pair.v1 = 110;        // 15 rows of cells
  pair.tilt_deg = kInside * edge / kDeg;
  EXPECT_EQ(Planes(config, pair), 1);
  pair.tilt_deg = kOutside * edge / kDeg;
  EXPECT_EQ(Planes(config, pair), 2);
}

// --- Final planes: planes within a cell of each other (here across a one-cell column
// without data, which growing cannot cross) merge when their normals agree within
// normal_tolerance_rad and each centroid lies within merge_distance_sigmas times the smaller
// of sigma and the larger of their RMS residuals of the other's plane.

PatchPair WithAGap() {
  PatchPair pair;
  pair.left_u1 = 95, pair.right_u0 = 100;  // cells 19 (pixels 95-99) hold no data
  pair.pivot_u = 97;                       // the gap's middle
  return pair;
}

TEST(MergeTolerance, FinalPlanesMergeAcrossAGapJustInsideTheDistanceTolerance) {
  // A checkerboard of 1.2 sigma: the residuals are above sigma, so the limit is 4 sigma.
  const double sigma = 0.0005;
  const PlaneDetectorConfig config = Config(sigma);
  PatchPair pair = WithAGap();
  pair.checker_m = 1.2 * sigma;
  pair.step_m = kInside * config.merge_distance_sigmas * sigma;
  EXPECT_EQ(Planes(config, pair), 1);
  pair.step_m = kOutside * config.merge_distance_sigmas * sigma;
  EXPECT_EQ(Planes(config, pair), 2);
}

TEST(MergeTolerance, FinalPlanesMergeOnlyWithinTheirOwnResidualsWhenTheseAreBelowTheNoise) {
  // A checkerboard of 0.5 sigma: the limit is 4 x 0.5 sigma = 2 sigma, however noisy the
  // sensor could be. Steps of 0.9 and 1.1 times that.
  const double sigma = 0.0005;
  const PlaneDetectorConfig config = Config(sigma);
  PatchPair pair = WithAGap();
  pair.checker_m = 0.5 * sigma;
  const double edge = config.merge_distance_sigmas * pair.checker_m;
  pair.step_m = kInside * edge;
  EXPECT_EQ(Planes(config, pair), 1);
  pair.step_m = kOutside * edge;
  EXPECT_EQ(Planes(config, pair), 2);
}

TEST(MergeTolerance, FinalPlanesMergeOnlyWithinTheAngleTolerance) {
  // Patches of 4 cells, turned about the gap's middle: each centroid is 12.5 px (64 mm) from
  // the pivot, 64 mm * sin(11 deg) = 12 mm off the other's plane, inside the distance limit
  // of 4 x min(5 mm, 4 mm) = 16 mm, so the angle decides.
  const double sigma = 0.005;
  const PlaneDetectorConfig config = Config(sigma);
  PatchPair pair = WithAGap();
  pair.left_u0 = 75, pair.right_u1 = 120;
  pair.checker_m = 0.004;
  pair.tilt_deg = kInside * config.normal_tolerance_rad / kDeg;
  EXPECT_EQ(Planes(config, pair), 1);
  pair.tilt_deg = kOutside * config.normal_tolerance_rad / kDeg;
  EXPECT_EQ(Planes(config, pair), 2);
}

}  // namespace
}  // namespace planegrip::perception
