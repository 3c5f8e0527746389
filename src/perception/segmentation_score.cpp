#include "planegrip/perception/segmentation_score.hpp"

#include <algorithm>
#include <string>

#include "planegrip/core/error.hpp"

namespace planegrip::perception {
namespace {

struct Candidate {
  double score;  // mean overlap ratio
  std::vector<int> machine;
  std::vector<int> truth;
  int kind;  // 0 correct, 1 over, 2 under
};

}  // namespace

SegmentationScore ScoreSegmentation(const std::vector<uint16_t>& machine,
                                    const std::vector<uint8_t>& truth, double tolerance,
                                    int first_truth_label) {
  if (machine.size() != truth.size()) {
    throw InputError("segmentation score: machine labels (" + std::to_string(machine.size()) +
                     " pixels) and ground truth (" + std::to_string(truth.size()) +
                     " pixels) differ in size");
  }
  if (!(tolerance > 0.5 && tolerance <= 1.0)) {
    throw InputError("segmentation score: tolerance must be in (0.5, 1]");
  }
  // Dense label ranges: machine 1..M, truth first..first+N-1 mapped to 0..N-1.
  int machine_count = 0, truth_count = 0;
  for (uint16_t m : machine) machine_count = std::max<int>(machine_count, m);
  for (uint8_t t : truth) {
    if (t >= first_truth_label) truth_count = std::max(truth_count, t - first_truth_label + 1);
  }
  std::vector<double> machine_pixels(machine_count + 1, 0.0), truth_pixels(truth_count, 0.0);
  std::vector<double> overlap(static_cast<size_t>(machine_count + 1) * truth_count, 0.0);
  for (size_t i = 0; i < machine.size(); ++i) {
    const int m = machine[i];
    const int t = truth[i] >= first_truth_label ? truth[i] - first_truth_label : -1;
    if (m > 0) machine_pixels[m] += 1.0;
    if (t >= 0) truth_pixels[t] += 1.0;
    if (m > 0 && t >= 0) overlap[static_cast<size_t>(m) * truth_count + t] += 1.0;
  }
  const auto O = [&](int m, int t) { return overlap[static_cast<size_t>(m) * truth_count + t]; };

  SegmentationScore score;
  for (int m = 1; m <= machine_count; ++m) score.machine_regions += machine_pixels[m] > 0;
  for (int t = 0; t < truth_count; ++t) score.truth_regions += truth_pixels[t] > 0;

  std::vector<Candidate> candidates;
  for (int m = 1; m <= machine_count; ++m) {
    for (int t = 0; t < truth_count; ++t) {
      const double o = O(m, t);
      if (o > 0 && o >= tolerance * machine_pixels[m] && o >= tolerance * truth_pixels[t]) {
        candidates.push_back({0.5 * (o / machine_pixels[m] + o / truth_pixels[t]), {m}, {t}, 0});
      }
    }
  }
  for (int t = 0; t < truth_count; ++t) {  // over-segmentation of truth region t
    if (truth_pixels[t] <= 0) continue;
    Candidate c{0.0, {}, {t}, 1};
    double sum = 0.0, ratios = 0.0;
    for (int m = 1; m <= machine_count; ++m) {
      const double o = O(m, t);
      if (o > 0 && o >= tolerance * machine_pixels[m]) {
        c.machine.push_back(m);
        sum += o;
        ratios += o / machine_pixels[m];
      }
    }
    if (c.machine.size() >= 2 && sum >= tolerance * truth_pixels[t]) {
      c.score = (ratios + sum / truth_pixels[t]) / (c.machine.size() + 1);
      candidates.push_back(c);
    }
  }
  for (int m = 1; m <= machine_count; ++m) {  // under-segmentation into machine region m
    if (machine_pixels[m] <= 0) continue;
    Candidate c{0.0, {m}, {}, 2};
    double sum = 0.0, ratios = 0.0;
    for (int t = 0; t < truth_count; ++t) {
      const double o = O(m, t);
      if (o > 0 && o >= tolerance * truth_pixels[t]) {
        c.truth.push_back(t);
        sum += o;
        ratios += o / truth_pixels[t];
      }
    }
    if (c.truth.size() >= 2 && sum >= tolerance * machine_pixels[m]) {
      c.score = (ratios + sum / machine_pixels[m]) / (c.truth.size() + 1);
      candidates.push_back(c);
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  std::vector<bool> machine_used(machine_count + 1, false), truth_used(truth_count, false);
  for (const Candidate& c : candidates) {
    bool free = true;
    for (int m : c.machine) free = free && !machine_used[m];
    for (int t : c.truth) free = free && !truth_used[t];
    if (!free) continue;
    for (int m : c.machine) machine_used[m] = true;
    for (int t : c.truth) truth_used[t] = true;
    if (c.kind == 0) {
      ++score.correct;
      score.correct_pairs.emplace_back(c.machine[0], c.truth[0] + first_truth_label);
    } else if (c.kind == 1) {
      ++score.over;
    } else {
      ++score.under;
    }
  }
  for (int m = 1; m <= machine_count; ++m) score.noise += machine_pixels[m] > 0 && !machine_used[m];
  for (int t = 0; t < truth_count; ++t) score.missed += truth_pixels[t] > 0 && !truth_used[t];
  std::sort(score.correct_pairs.begin(), score.correct_pairs.end());
  for (int t = 0; t < truth_count; ++t) {
    if (truth_pixels[t] <= 0) continue;
    bool correct = false;
    for (const auto& pair : score.correct_pairs)
      correct = correct || pair.second == t + first_truth_label;
    score.truth.push_back({t + first_truth_label, static_cast<int>(truth_pixels[t]), correct});
  }
  return score;
}

SegmentationScore ScoreDetection(const PlaneDetection& detection,
                                 const sensor::OrganizedCloud& cloud,
                                 const std::vector<uint8_t>& truth, double tolerance,
                                 int first_truth_label) {
  SegmentationScore score =
      ScoreSegmentation(detection.labels, truth, tolerance, first_truth_label);
  if (score.correct_pairs.empty()) return score;
  if (cloud.size() != truth.size()) {
    throw InputError("segmentation score: cloud and ground truth differ in size");
  }
  int max_label = 0;
  for (const auto& pair : score.correct_pairs) max_label = std::max(max_label, pair.second);
  std::vector<PointMoments> moments(max_label + 1);
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] < first_truth_label || truth[i] > max_label || !cloud.IsValid(i)) continue;
    moments[truth[i]].Add(cloud.Point(i).cast<double>());
  }
  double sum = 0.0;
  int count = 0;
  const Eigen::Vector3d viewpoint = cloud.viewpoint_m.cast<double>();
  for (const auto& [m, t] : score.correct_pairs) {
    const PlaneFit fit = FitPlane(moments[t], viewpoint);
    if (!fit.valid) continue;
    const double angle = UnorientedAngle(detection.planes[m - 1].plane.normal, fit.plane.normal);
    score.pair_orientation_errors_rad.push_back(angle);
    sum += angle;
    ++count;
  }
  score.orientation_error_rad = count > 0 ? sum / count : 0.0;
  return score;
}

}  // namespace planegrip::perception
