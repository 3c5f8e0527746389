#include "planegrip/perception/plane_detector.hpp"

#include <cmath>

#include "detector/stages.hpp"
#include "planegrip/core/error.hpp"

namespace planegrip::perception {

std::string to_string(DetectionStatus status) {
  switch (status) {
    case DetectionStatus::kNoValidPoints:
      return "no_valid_points";
    case DetectionStatus::kNoPlanes:
      return "no_planes";
    case DetectionStatus::kOk:
      return "ok";
  }
  return "unknown";
}

void ValidateConfig(const PlaneDetectorConfig& c) {
  const auto fail = [](const std::string& field, const std::string& range) {
    throw InputError("plane detector: " + field + " must be " + range);
  };
  if (c.cell_size_px < 2 || c.cell_size_px > 64) fail("cell_size_px", "in 2..64");
  if (!(c.split_rms_sigmas > 0.0 && c.split_rms_sigmas <= 10.0)) {
    fail("split_rms_sigmas", "in (0, 10]");
  }
  if (!(c.split_gain > 0.0 && c.split_gain < 1.0)) fail("split_gain", "in (0, 1)");
  if (!(c.normal_tolerance_rad > 0.0 && c.normal_tolerance_rad < M_PI / 2)) {
    fail("normal_tolerance_deg", "in (0, 90)");
  }
  if (c.max_noise_cells < 0) fail("max_noise_cells", ">= 0");
  if (c.leftover_min_pixels != 0 && c.leftover_min_pixels < 25) {
    fail("leftover_min_pixels", "0 (off) or at least 25");
  }
  if (!(c.min_valid_fraction > 0.0 && c.min_valid_fraction <= 1.0)) {
    fail("min_valid_fraction", "in (0, 1]");
  }
  if (!(c.planarity_sigmas > 0.0)) fail("planarity_sigmas", "> 0");
  if (!(c.depth_jump_ratio > 0.0)) fail("depth_jump_ratio", "> 0");
  if (!(c.merge_distance_sigmas > 0.0)) fail("merge_distance_sigmas", "> 0");
  if (!(c.pixel_distance_sigmas > 0.0)) fail("pixel_distance_sigmas", "> 0");
  const auto& n = c.noise;
  if (!(n.constant_m >= 0.0 && n.linear >= 0.0 && n.quadratic_per_m >= 0.0) ||
      !(n.constant_m + n.linear + n.quadratic_per_m > 0.0) || !std::isfinite(n.constant_m) ||
      !std::isfinite(n.linear) || !std::isfinite(n.quadratic_per_m)) {
    fail("noise", "non-negative and finite, and not all zero");
  }
}

struct PlaneDetector::Stages {
  explicit Stages(const PlaneDetectorConfig& config) : cell_fitter(config) {}

  detector::CellFitter cell_fitter;
  detector::Cells cells;
  detector::RegionGrower region_grower;
  detector::Planes planes;
  detector::PixelAssigner pixel_assigner;
  detector::CellLabels cell_labels;
  detector::PixelStages pixel_stages;
  detector::PlaneFinisher finisher;
  int width = 0, height = 0;  ///< the resolution the plane list has room for
};

PlaneDetector::PlaneDetector(const PlaneDetectorConfig& config) : config_(config) {
  ValidateConfig(config_);
  stages_ = std::make_unique<Stages>(config_);
}

PlaneDetector::~PlaneDetector() = default;
PlaneDetector::PlaneDetector(PlaneDetector&&) noexcept = default;
PlaneDetector& PlaneDetector::operator=(PlaneDetector&&) noexcept = default;

// One frame, top to bottom: each stage reads what the ones before it made.
void PlaneDetector::Detect(const sensor::OrganizedCloud& cloud, PlaneDetection* result) {
  const size_t n = cloud.size();
  if (cloud.width < 0 || cloud.height < 0 || cloud.x.size() != n || cloud.y.size() != n ||
      cloud.z.size() != n) {
    throw InputError("plane detector: the cloud's coordinate arrays do not match its " +
                     std::to_string(cloud.width) + " x " + std::to_string(cloud.height) + " size");
  }
  result->status = DetectionStatus::kNoValidPoints;
  result->width = cloud.width;
  result->height = cloud.height;
  result->planes.clear();
  result->hull_points_m.clear();
  result->labels.assign(n, 0);
  result->valid_pixels = 0;
  result->cells = 0;
  result->planar_cells = 0;
  if (n == 0) return;
  const bool pixel_stages = config_.grow_pixels || config_.leftover_min_pixels > 0;
  const detector::Frame frame{config_,     cloud,        cloud.viewpoint_m.cast<double>(),
                              cloud.width, cloud.height, pixel_stages};
  Stages& s = *stages_;

  // 1. A plane per cell.
  s.cell_fitter.Fit(frame, &s.cells);
  result->valid_pixels = s.cells.valid_pixels;
  result->cells = static_cast<int>(s.cells.cells.size());
  result->planar_cells = s.cells.planar_cells;
  if (s.cells.valid_pixels == 0) return;
  result->status = DetectionStatus::kNoPlanes;
  if (cloud.width != s.width || cloud.height != s.height) {  // room for every plane
    s.width = cloud.width;
    s.height = cloud.height;
    const size_t leftover =
        config_.leftover_min_pixels > 0 ? n / config_.leftover_min_pixels + 1 : 0;
    s.planes.regions.reserve(s.cells.cells.size() + leftover);
  }
  // 2. Regions of cells, merged, the noise dropped.
  s.region_grower.Run(frame, s.cells, &s.planes);
  if (s.planes.regions.empty()) return;
  // 3. The pixels: from the cells, then one by one.
  uint16_t* labels = result->labels.data();
  s.pixel_assigner.Run(frame, s.cells, s.planes, labels, &s.cell_labels);
  if (config_.grow_pixels) s.pixel_stages.Grow(frame, s.planes, labels);
  if (config_.leftover_min_pixels > 0) s.pixel_stages.FindLeftover(frame, &s.planes, labels);
  if (config_.grow_pixels) s.pixel_stages.Contest(frame, s.planes, labels);
  // 4. The planes refitted to their pixels, merged, ordered, with their hulls.
  s.finisher.Run(frame, s.cells, s.cell_labels, &s.planes, result);
  if (!result->planes.empty()) result->status = DetectionStatus::kOk;
}

ImageSides PlaneReachesImageSides(const PlaneDetection& detection, int plane) {
  ImageSides sides;
  if (plane < 0 || plane >= static_cast<int>(detection.planes.size()) || detection.width < 3 ||
      detection.labels.size() != static_cast<size_t>(detection.width) * detection.height) {
    return sides;
  }
  const uint16_t label = static_cast<uint16_t>(plane + 1);
  for (int v = 0; v < detection.height; ++v) {
    const uint16_t* row = detection.labels.data() + static_cast<size_t>(v) * detection.width;
    sides.left = sides.left || row[0] == label || row[1] == label;
    sides.right =
        sides.right || row[detection.width - 1] == label || row[detection.width - 2] == label;
  }
  return sides;
}

}  // namespace planegrip::perception
