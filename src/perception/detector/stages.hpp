#pragma once

// The plane detector's stages, private to the perception library. PlaneDetector::Detect
// (plane_detector.cpp) calls them in this order, each taking what earlier stages made as
// const input and filling its own output:
//
//   1. cells.cpp     CellFitter      cloud -> Cells: a plane per cell, judged against the noise
//   2. regions.cpp   RegionGrower    Cells -> Planes: cells grown into regions, merged, the
//                                    noise dropped; each cell's plane label
//   3. pixels.cpp    PixelAssigner   Cells, Planes -> the label image, and the boundary
//                                    pixels' moments, the planes that meet and each
//                                    plane's row extremes (CellLabels)
//                    PixelStages     the label image, grown pixel by pixel (grow_pixels),
//                                    with leftover planes added to Planes, and contested
//                                    against the planes refitted to their interiors
//   4. finish.cpp    PlaneFinisher   everything above -> PlaneDetection: the planes refitted
//                                    to their pixels, coplanar ones merged, hulls and order
//
// Each stage owns the scratch buffers it needs and keeps them from frame to frame, so a
// detector used at one resolution allocates nothing after its first frame.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "planegrip/core/plane.hpp"
#include "planegrip/perception/plane_detector.hpp"
#include "planegrip/sensor/organized_cloud.hpp"

namespace planegrip::perception::detector {

constexpr int kMaxPlanes = 65535;  // labels are 16-bit

/// What every stage reads: the settings and the frame.
struct Frame {
  const PlaneDetectorConfig& config;
  const sensor::OrganizedCloud& cloud;
  Eigen::Vector3d viewpoint_m;
  int width = 0, height = 0;
  /// Whether any stage after the cells labels pixels one by one (grow_pixels, leftover).
  bool pixel_stages = false;

  double Sigma(double depth_m) const { return config.noise.Sigma(depth_m); }
  /// Depth, for the noise model: the distance from the viewpoint along Z.
  double Depth(const Eigen::Vector3d& p) const { return std::abs(p.z() - viewpoint_m.z()); }
};

/// The pixel stages' bound on a pixel's distance from its plane, in float: `sigmas` times the
/// sensor's noise at the pixel's depth (DepthNoiseModel::Sigma, whose a + d (b + q d) it is).
struct PixelNoiseBound {
  PixelNoiseBound(const sensor::DepthNoiseModel& noise, double sigmas)
      : a(static_cast<float>(noise.constant_m)),
        b(static_cast<float>(noise.linear)),
        q(static_cast<float>(noise.quadratic_per_m)),
        factor(static_cast<float>(sigmas)) {}
  float operator()(float depth) const { return factor * (a + depth * (b + q * depth)); }
  float a, b, q, factor;
};

/// The depth-jump rule, the one test of every stage for a discontinuity between neighbouring
/// pixels: their depths differ by more than depth_jump_ratio of the depth at the pixel the
/// stage comes from (the pixel grown from; for a cell, its reference point, which stands for
/// all its pixels so that the cell's pixels share one threshold).
struct DepthJump {
  explicit DepthJump(const Frame& frame)
      : ratio(static_cast<float>(frame.config.depth_jump_ratio)),
        vz(static_cast<float>(frame.viewpoint_m.z())) {}
  /// The largest step in depth from a pixel at depth `from_z` that is not a jump.
  float Limit(float from_z) const { return ratio * std::abs(from_z - vz); }
  bool operator()(float from_z, float to_z) const {
    return std::abs(to_z - from_z) > Limit(from_z);
  }
  float ratio, vz;
};

/// The 4-neighbours of pixel i of a w x h image, -1 where the image ends.
inline void FourNeighbours(int i, int w, int h, int* out) {
  const int u = i % w, v = i / w;
  out[0] = u > 0 ? i - 1 : -1;
  out[1] = u + 1 < w ? i + 1 : -1;
  out[2] = v > 0 ? i - w : -1;
  out[3] = v + 1 < h ? i + w : -1;
}

/// Moment sums of points about a reference point: count, 3 first, 6 second moments (xx, xy,
/// xz, yy, yz, zz), in double, or in float for the few pixels of one cell.
constexpr int kMomentSums = 10;
inline void AddToSums(double* s, double dx, double dy, double dz) {
  s[0] += 1, s[1] += dx, s[2] += dy, s[3] += dz;
  s[4] += dx * dx, s[5] += dx * dy, s[6] += dx * dz, s[7] += dy * dy, s[8] += dy * dz;
  s[9] += dz * dz;
}
template <typename T>
PointMoments MomentsFromSums(const T* s, const Eigen::Vector3d& ref) {
  PointMoments m;
  const double n = s[0];
  if (!(n > 0.5)) return m;
  const Eigen::Vector3d shift(s[1] / n, s[2] / n, s[3] / n);
  m.count = n;
  m.mean = ref + shift;
  m.scatter << s[4], s[5], s[6], s[5], s[7], s[8], s[6], s[8], s[9];
  m.scatter -= n * shift * shift.transpose();
  return m;
}

// ---- Stage 1: cells ---------------------------------------------------------------------

constexpr int kSeedBuckets = 16;

struct Cell {
  PointMoments moments;  // valid only when planar
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();
  float depth = 0.0f;          // mean depth, for the noise model
  float footprint_m2 = 0.0f;   // surface area per pixel
  float cos_tolerance = 1.0f;  // cosine of the normal tolerance for joining this cell
  uint8_t seed_bucket = 0;     // seed order: residual relative to its limit, 0 best
  Eigen::Vector3f ref_m = Eigen::Vector3f::Zero();  // a valid point of the cell
  int valid = 0;
  bool planar = false;
};

/// The image cut into cells of size_px (the last row and column may be smaller), row by row.
struct Cells {
  int size_px = 0, cells_x = 0, cells_y = 0;
  std::vector<Cell> cells;
  int valid_pixels = 0;
  int planar_cells = 0;
};

/// A least-squares plane per cell with enough valid pixels and no depth jump; planar when its
/// residual is within the noise at its depth.
class CellFitter {
 public:
  explicit CellFitter(const PlaneDetectorConfig& config);
  void Fit(const Frame& frame, Cells* out);

 private:
  void Prepare(const Frame& frame, Cells* out);
  template <int K>
  void FitStrip(const Frame& frame, int cy, Cells* out);
  template <int K>
  void SetReferences(const Frame& frame, int v0, int size_px, int cells_x);
  template <int K>
  void SumStripColumns(const Frame& frame, int v0, int size_px);
  bool StartCell(const Frame& frame, const float* sums, const Eigen::Vector3d& ref, int cell_width,
                 int cell_height, Cell* cell, int slot);
  void SolveBatch(int count);
  void FinishCell(const Frame& frame, int slot, Cell* cell) const;

  double cos_tolerance_ = 0.0, sin_tolerance_ = 0.0, normal_tolerance_rad_ = 0.0;
  double full_cell_grid_ = 0.0;
  int width_ = 0, height_ = 0;
  std::vector<float> strip_;  ///< per-column sums and references of one strip of cells
  /// The candidate planar cells of one strip, field by field (kBatchFields arrays of
  /// batch_stride_), so their eigenvalues are solved side by side; and their cell indices.
  std::vector<double> batch_;
  std::vector<int> batch_cells_;
  size_t batch_stride_ = 0;
};

// ---- Stage 2: regions -------------------------------------------------------------------

struct Region {
  PointMoments moments;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  double mean_square = 0.0;   // mean squared residual at the last refit (lambda_0)
  double fitted_count = 0.0;  // moments.count at the last refit
  int cells = 0;
  int parent = 0;              // union-find for merging
  double footprint_sum = 0.0;  // sum over planar cells of valid * footprint
  double footprint_pixels = 0.0;
};

/// A region's plane from its moments: the normal alone (no covariance, unlike FitPlane),
/// towards the viewpoint. Left as it was, and false, when the points span no plane.
bool Refit(const Eigen::Vector3d& viewpoint_m, Region* region);

/// How a refitted region is seen and how well it fits: |cos| between its normal and the ray
/// to its centroid, and its RMS residual in sigmas of the noise model there.
struct FitQuality {
  double view_cos;
  double rms_sigmas;
};
FitQuality Quality(const Frame& frame, const Region& region);

/// The planes so far, in label order (label k is regions[k - 1]): first those the cells
/// formed, largest first (from_cells of them), then any the pixel stages add.
struct Planes {
  std::vector<Region> regions;
  size_t from_cells = 0;
  std::vector<int> cell_label;  ///< per cell, the label of its plane, 0 none
};

/// Planar cells grown into regions (best seeds first), adjacent regions that agree merged,
/// regions of max_noise_cells or fewer cells and veils along depth steps dropped.
class RegionGrower {
 public:
  void Run(const Frame& frame, const Cells& cells, Planes* out);

 private:
  void Grow(const Frame& frame, const Cells& cells);
  void Merge(const Frame& frame, const Cells& cells);
  void SplitCreases(const Frame& frame, const Cells& cells);
  bool SplitOnce(const Frame& frame, const Cells& cells, size_t r);
  void Select(const Frame& frame, const Cells& cells, Planes* out);
  int FindRoot(int region);

  std::vector<Region> regions_;
  std::vector<int> cell_region_;  ///< region index per cell, -1 none
  std::vector<int> seed_order_, bucket_start_, queue_;
  std::vector<int> kept_;           ///< the kept regions, in label order
  std::vector<int> split_members_;  ///< SplitCreases' cells of one region, and their sides
  std::vector<uint8_t> split_side_, split_best_side_;
  std::vector<uint16_t> relabel_;
};

// ---- Stage 3: pixels --------------------------------------------------------------------

/// What labelling the pixels from the cells found besides the label image.
struct CellLabels {
  /// Per cell, 0 when its pixels went whole to its plane (or to none), else the number of
  /// candidate planes its pixels were decided among one by one (a boundary cell).
  std::vector<uint8_t> boundary;
  /// Per plane, the moments of its pixels in boundary cells (left empty when the pixel
  /// stages follow: they move pixels, and the finish sums every plane's from the labels).
  std::vector<PointMoments> boundary_moments;
  /// Planes that meet in a 3 x 3 cell neighbourhood (indices, smaller first; repeats):
  /// candidates of the final merge.
  std::vector<std::pair<int, int>> near_pairs;
  /// Per plane and row (index plane * height + v), the leftmost and rightmost pixel it was
  /// given (max int and -1 in a row it has none), for the hulls; left empty when the pixel
  /// stages follow.
  std::vector<int> row_min, row_max;

  void ExtendRow(int label, int v, int height, int first, int last) {
    const size_t slot = static_cast<size_t>(label - 1) * height + v;
    row_min[slot] = std::min(row_min[slot], first);
    row_max[slot] = std::max(row_max[slot], last);
  }
};

/// Interior cells give all their pixels to their plane; in boundary cells (next to another
/// plane or to no plane) each pixel goes to the nearest candidate plane of the 3 x 3
/// neighbouring cells within pixel_distance_sigmas. Writes `labels` (all 0 on entry).
class PixelAssigner {
 public:
  void Run(const Frame& frame, const Cells& cells, const Planes& planes, uint16_t* labels,
           CellLabels* out);

 private:
  void DecideCellPixels(const Frame& frame, const Planes& planes, const int* candidates, int count,
                        Eigen::Vector3f ref, int u0, int u1, int v0, int v1, uint16_t* labels,
                        bool moments_and_rows, CellLabels* out) const;

  std::vector<int> padded_label_;  ///< cell labels with a border of 0, for neighbourhoods
};

/// The stages that label pixels one by one, on the label image the cells left.
class PixelStages {
 public:
  /// Planes grow breadth first into unlabelled pixels beside them within the noise, across no
  /// depth jump (grow_pixels).
  void Grow(const Frame& frame, const Planes& planes, uint16_t* labels);
  /// Planes in what is still unlabelled, seeded where a 5 x 5 window is planar; each kept
  /// one (leftover_min_pixels or more) is appended to planes->regions with its label.
  void FindLeftover(const Frame& frame, Planes* planes, uint16_t* labels);
  /// Where two planes' pixels meet, each pixel moves to the nearer plane, each plane first
  /// refitted to its interior pixels (grow_pixels).
  void Contest(const Frame& frame, const Planes& planes, uint16_t* labels);

 private:
  void Prepare(const Frame& frame);
  void CollectSeeds(const Frame& frame, const uint16_t* labels);
  void FitContestPlanes(const Frame& frame, const Planes& planes, const uint16_t* labels);

  int width_ = 0, height_ = 0;
  std::vector<int> queue_;                    ///< pixels whose neighbours are looked at next
  std::vector<uint8_t> tried_;                ///< leftover pixels a failed plane held
  std::vector<std::pair<float, int>> seeds_;  ///< (fit score, pixel), best first
  std::vector<float> contest_planes_;         ///< per plane (n, d) as floats, for the contest
  std::vector<double> contest_sums_;          ///< per plane moment sums of its interior pixels
};

// ---- Stage 4: finish --------------------------------------------------------------------

/// Each plane refitted by least squares to its pixels (with fit_interior_pixels, to those off
/// its edge); planes that meet and are one plane within the noise merged; their order,
/// labels, extents and hulls, into the result. Takes the planes' regions to update.
class PlaneFinisher {
 public:
  void Run(const Frame& frame, const Cells& cells, const CellLabels& cell_labels, Planes* planes,
           PlaneDetection* result);

 private:
  void Prepare(const Frame& frame, const Cells& cells);
  void CollectMoments(const Frame& frame, const Cells& cells, const CellLabels& cell_labels,
                      Planes* planes, PlaneDetection* result);
  void SumLabelledPixels(const Frame& frame, const Planes& planes, const uint16_t* labels,
                         size_t pixels);
  void ScanPlaneEdges(const Frame& frame, const Planes& planes, const uint16_t* labels);
  void RecordPlanesNear(const uint16_t* labels, int u, int v);
  bool MergeCoplanarPlanes(const Frame& frame, Planes* planes, std::vector<DetectedPlane>* out);
  void FitPlanes(const Frame& frame, const Planes& planes, std::vector<DetectedPlane>* out);
  size_t Renumber(const Frame& frame, const CellLabels& cell_labels, const Planes& planes,
                  bool merged, PlaneDetection* result);
  void WriteHulls(const Frame& frame, size_t kept, PlaneDetection* result);

  int width_ = 0, height_ = 0;
  size_t cell_count_ = 0;
  /// Per plane, the moments of all its labelled pixels (with the pixel stages).
  std::vector<PointMoments> label_moments_;
  std::vector<PointMoments> interior_moments_;  ///< per plane, its pixels off its edge
  /// The final merge's candidates: the cells' near pairs, and with the pixel stages the
  /// planes whose pixels come within kMeetRadiusPx of each other.
  std::vector<std::pair<int, int>> near_pairs_;
  std::vector<int> plane_parent_;            ///< union-find of the final merge
  std::vector<double> label_sums_;           ///< per plane moment sums of some of its pixels
  std::vector<Eigen::Vector3d> label_refs_;  ///< per plane the point those sums are about
  std::vector<uint8_t> edge_row_;            ///< per pixel of a row, 1 on the edge of its plane
  std::vector<int> row_min_, row_max_;
  std::vector<int> order_;
  std::vector<DetectedPlane> sorted_;
  std::vector<uint16_t> relabel_;
  std::vector<Eigen::Vector2d> hull_input_, hull_output_;
};

}  // namespace planegrip::perception::detector
