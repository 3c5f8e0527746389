// Plane detection speed: one thread, back-projection included, on a 224 x 171 pico flex frame
// (the paper's sensor; a synthetic box scene with time-of-flight noise), on a real 640 x 480
// Kinect frame (../shared/data), and on that frame resampled to the paper's 224 x 171 (the
// frame the comparison with CAPE uses: docs/BENCHMARK.md). Targets: 0.25 ms and 1.5 ms per
// frame.
// With -DPLANEGRIP_WITH_PCL=ON, PCL's integral-image normals plus
// OrganizedMultiPlaneSegmentation are timed on the same Kinect frame.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <vector>

#include "planegrip/io/png_io.hpp"
#include "planegrip/io/segcomp_reader.hpp"
#include "planegrip/io/yaml_config.hpp"
#include "planegrip/perception/plane_detector.hpp"
#include "support/synthetic_scene.hpp"

#ifdef PLANEGRIP_WITH_PCL
#include <pcl/features/integral_image_normal.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>
#endif

namespace planegrip {
namespace {

constexpr double kDeg = M_PI / 180.0;
const std::string kData = PLANEGRIP_TEST_DATA_DIR;
const std::string kKinectFrame = kData + "/kinect-box/box_142255.814212_depth_mm.png";

struct DepthFrame {
  sensor::DepthImage depth;
  sensor::PinholeCamera camera;
  double scale_m = 0.001;
  perception::PlaneDetectorConfig config;
};

DepthFrame PicoFlexFrame() {
  testing::Scene scene;
  scene.boxes.push_back({{0.5725, 0.0, 0.075}, {0.205, 0.270, 0.150}, 0.0});
  scene.X_WC = testing::LookingForward({0.155, 0.450, 0.163}, 10 * kDeg, -45 * kDeg);
  DepthFrame frame;
  frame.camera = sensor::CameraFromFov(224, 171, 60 * kDeg, 45 * kDeg);
  // 4 mm noise; no return beyond 4 m, the pico flex's range.
  frame.depth = testing::RenderDepth(scene, frame.camera, 0.004, 1, 4.0);
  frame.config = perception::DetectorPreset("paper");
  return frame;
}

DepthFrame KinectFrame() {
  DepthFrame frame;
  const sensor::DepthSensorConfig sensor = io::LoadDepthSensorConfig(
      std::string(PLANEGRIP_SOURCE_DIR) + "/config/sensors/kinect_box.yaml");
  frame.depth = io::ReadDepthPng(kKinectFrame);
  frame.camera = sensor.camera;
  frame.scale_m = sensor.depth_scale_m;
  frame.config = perception::DetectorPreset("kinect");
  frame.config.noise = sensor.noise;
  return frame;
}

// The Kinect frame at 224 x 171 by nearest neighbour (source pixel floor(u * 640 / 224), as
// OpenCV's INTER_NEAREST, so that no depth is averaged across an edge), the intrinsics scaled
// alike, with the paper preset and the Kinect's noise.
DepthFrame KinectFrameAt224x171() {
  const DepthFrame full = KinectFrame();
  constexpr int kWidth = 224, kHeight = 171;
  DepthFrame frame;
  frame.depth.width = kWidth;
  frame.depth.height = kHeight;
  frame.depth.data.resize(static_cast<size_t>(kWidth) * kHeight);
  const double sx = static_cast<double>(full.depth.width) / kWidth;
  const double sy = static_cast<double>(full.depth.height) / kHeight;
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      const int su = static_cast<int>(u * sx), sv = static_cast<int>(v * sy);
      frame.depth.data[static_cast<size_t>(v) * kWidth + u] =
          full.depth.data[static_cast<size_t>(sv) * full.depth.width + su];
    }
  }
  frame.camera = full.camera;
  frame.camera.width_px = kWidth;
  frame.camera.height_px = kHeight;
  frame.camera.fx_px /= sx, frame.camera.cx_px /= sx;
  frame.camera.fy_px /= sy, frame.camera.cy_px /= sy;
  frame.scale_m = full.scale_m;
  frame.config = perception::DetectorPreset("paper");
  frame.config.noise = full.config.noise;
  return frame;
}

void RunDetection(benchmark::State& state, const DepthFrame& frame) {
  perception::PlaneDetector detector(frame.config);
  perception::PlaneDetection result;
  sensor::OrganizedCloud cloud;
  for (auto _ : state) {
    sensor::BackProject(frame.depth, frame.camera, frame.scale_m, &cloud);
    detector.Detect(cloud, &result);
    benchmark::DoNotOptimize(result.planes.data());
  }
  state.counters["planes"] = static_cast<double>(result.planes.size());
  state.counters["pixels"] = static_cast<double>(cloud.size());
}

// The fastest repetition: on a machine shared with other work, the least-disturbed estimate
// (make bench runs many short repetitions and reports it beside the median).
double Fastest(const std::vector<double>& times) {
  return times.empty() ? 0.0 : *std::min_element(times.begin(), times.end());
}

void BM_Detect_PicoFlex_224x171(benchmark::State& state) { RunDetection(state, PicoFlexFrame()); }
BENCHMARK(BM_Detect_PicoFlex_224x171)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(0.2)
    ->ComputeStatistics("min", Fastest);

void BM_Detect_Kinect_640x480(benchmark::State& state) {
  if (!std::filesystem::exists(kKinectFrame)) {
    state.SkipWithError(("shared data not found: " + kKinectFrame).c_str());
    return;
  }
  RunDetection(state, KinectFrame());
}
BENCHMARK(BM_Detect_Kinect_640x480)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(0.2)
    ->ComputeStatistics("min", Fastest);

void BM_Detect_Kinect_224x171(benchmark::State& state) {
  if (!std::filesystem::exists(kKinectFrame)) {
    state.SkipWithError(("shared data not found: " + kKinectFrame).c_str());
    return;
  }
  RunDetection(state, KinectFrameAt224x171());
}
BENCHMARK(BM_Detect_Kinect_224x171)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(0.2)
    ->ComputeStatistics("min", Fastest);

void BM_Detect_SegCompAbw_512x512(benchmark::State& state) {
  const std::string path = kData + "/segcomp-abw/abw.test.0.range";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("shared data not found: " + path).c_str());
    return;
  }
  const sensor::OrganizedCloud cloud = io::ReadSegCompRange(path);
  perception::PlaneDetector detector(perception::DetectorPreset("segcomp-abw"));
  perception::PlaneDetection result;
  for (auto _ : state) {
    detector.Detect(cloud, &result);
    benchmark::DoNotOptimize(result.planes.data());
  }
  state.counters["planes"] = static_cast<double>(result.planes.size());
}
BENCHMARK(BM_Detect_SegCompAbw_512x512)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(0.2)
    ->ComputeStatistics("min", Fastest);

#ifdef PLANEGRIP_WITH_PCL
void BM_Pcl_OrganizedMultiPlane_Kinect_640x480(benchmark::State& state) {
  if (!std::filesystem::exists(kKinectFrame)) {
    state.SkipWithError(("shared data not found: " + kKinectFrame).c_str());
    return;
  }
  const DepthFrame frame = KinectFrame();
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->width = frame.depth.width;
  cloud->height = frame.depth.height;
  cloud->is_dense = false;
  cloud->points.resize(frame.depth.data.size());
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> normals;
  normals.setNormalEstimationMethod(normals.COVARIANCE_MATRIX);
  normals.setMaxDepthChangeFactor(0.02f);
  normals.setNormalSmoothingSize(10.0f);
  pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> segmentation;
  segmentation.setMinInliers(1000);
  segmentation.setAngularThreshold(3.0 * kDeg);
  segmentation.setDistanceThreshold(0.02);
  size_t planes = 0;
  for (auto _ : state) {
    sensor::OrganizedCloud ours;
    sensor::BackProject(frame.depth, frame.camera, frame.scale_m, &ours);
    for (size_t i = 0; i < ours.size(); ++i) {
      cloud->points[i].x = ours.x[i], cloud->points[i].y = ours.y[i],
      cloud->points[i].z = ours.z[i];
    }
    pcl::PointCloud<pcl::Normal>::Ptr normal_cloud(new pcl::PointCloud<pcl::Normal>);
    normals.setInputCloud(cloud);
    normals.compute(*normal_cloud);
    std::vector<pcl::PlanarRegion<pcl::PointXYZ>,
                Eigen::aligned_allocator<pcl::PlanarRegion<pcl::PointXYZ>>>
        regions;
    segmentation.setInputNormals(normal_cloud);
    segmentation.setInputCloud(cloud);
    segmentation.segment(regions);
    planes = regions.size();
  }
  state.counters["planes"] = static_cast<double>(planes);
}
BENCHMARK(BM_Pcl_OrganizedMultiPlane_Kinect_640x480)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(0.2)
    ->ComputeStatistics("min", Fastest);
#endif

}  // namespace
}  // namespace planegrip

BENCHMARK_MAIN();
