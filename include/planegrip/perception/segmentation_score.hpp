#pragma once

#include <cstdint>
#include <vector>

#include "planegrip/perception/plane_detector.hpp"
#include "planegrip/sensor/organized_cloud.hpp"

namespace planegrip::perception {

/// The comparison of a machine segmentation with a ground truth of Hoover et al., "An
/// experimental comparison of range image segmentation algorithms" (PAMI 1996), as defined
/// in ../shared/data/README.md.
struct SegmentationScore {
  int truth_regions = 0;
  int machine_regions = 0;
  int correct = 0;
  int over = 0;   ///< ground-truth regions split into several machine regions
  int under = 0;  ///< machine regions that merge several ground-truth regions
  int missed = 0;
  int noise = 0;
  /// Each ground-truth region: its label, its pixel count, and whether it was found correctly.
  struct TruthRegion {
    int label = 0;
    int pixels = 0;
    bool correct = false;
  };
  std::vector<TruthRegion> truth;
  /// Correct detections as (machine label, truth label).
  std::vector<std::pair<int, int>> correct_pairs;
  /// Mean angle between the normals of the correct pairs, radians (0 when there are none).
  double orientation_error_rad = 0.0;
  /// The angle of each correct pair whose truth region has a plane fit, radians.
  std::vector<double> pair_orientation_errors_rad;
};

/// Scores `machine` (0 = no region, k = region k) against `truth` (labels below
/// `first_truth_label` are not regions) at overlap tolerance `tolerance` in (0.5, 1].
/// Where a region could be classified two ways, the classification with the higher mean
/// overlap ratio wins. Orientation error is left at 0 (see ScoreSegmentationWithPlanes).
/// Throws InputError when the label images differ in size or the tolerance is out of range.
SegmentationScore ScoreSegmentation(const std::vector<uint16_t>& machine,
                                    const std::vector<uint8_t>& truth, double tolerance,
                                    int first_truth_label = 10);

/// ScoreSegmentation of a detection, with the orientation error: each correct pair's angle
/// between the detected normal and the least-squares plane of the truth region's points.
SegmentationScore ScoreDetection(const PlaneDetection& detection,
                                 const sensor::OrganizedCloud& cloud,
                                 const std::vector<uint8_t>& truth, double tolerance,
                                 int first_truth_label = 10);

}  // namespace planegrip::perception
