#include "planegrip/perception/plane_detector.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "planegrip/core/eigen_batch.hpp"
#include "planegrip/core/error.hpp"
#include "planegrip/core/vector_registers.hpp"

namespace planegrip::perception {

namespace {
constexpr int kSeedBuckets = 16;
constexpr int kMaxPlanes = 65535;  // labels are 16-bit
// Per-column arrays of a strip of cells: the sums (count, 3 first, 6 second moments, jumps),
// then each column's cell reference point, jump threshold and whether it starts a cell.
constexpr int kColumnSums = 11;
constexpr int kRefX = 11, kRefY = 12, kRefZ = 13, kJump = 14, kFirstColumn = 15;
constexpr int kStripArrays = 16;
// The fields of the cell batch: the eigen batch's (core/eigen_batch.hpp: a cell's matrix,
// scatter / count, and its planarity limit squared; lambda_0..2 and the normal, unoriented),
// then the cell's own. In: count, noise sigma and grid factor. Out: the cosine of the cell's
// normal tolerance and its footprint.
enum BatchField {
  kCount = kEigenBatchFields,
  kSigma,
  kGrid,  // in
  kCosTolerance,
  kFootprint,  // out
  kBatchFields
};
// Newton steps from t = 0 for every cell of a batch before the few not settled (to
// kCellEigenTolerance) go on in ComputeSmallestEigenpair (the count measured:
// docs/BENCHMARK.md).
constexpr int kCellNewtonSteps = 6;
// A cell's sum of one array over its columns: K of them, or `columns` for K = 0.
template <int K>
inline float SumColumns(const float* column, int columns) {
  float sum = 0.0f;
  for (int u = 0; u < (K > 0 ? K : columns); ++u) sum += column[u];
  return sum;
}
// Four floats in a register (SSE on x86, NEON on ARM), through GCC's and Clang's vector
// extensions; comparisons give all-ones lanes, and Keep4 masks lanes to +0 (a NaN lane is
// masked away, not multiplied by zero).
using V4f = float __attribute__((vector_size(16)));
using V4i = int32_t __attribute__((vector_size(16)));
inline V4f Load4(const float* p) {
  V4f v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline V4f Keep4(V4f v, V4i mask) { return reinterpret_cast<V4f>(reinterpret_cast<V4i>(v) & mask); }
inline V4f Abs4(V4f v) {
  return reinterpret_cast<V4f>(reinterpret_cast<V4i>(v) &
                               V4i{0x7fffffff, 0x7fffffff, 0x7fffffff, 0x7fffffff});
}

// The pixel stages' bound on a pixel's distance from its plane, in float: `sigmas` times the
// sensor's noise at the pixel's depth (DepthNoiseModel::Sigma, whose a + d (b + q d) it is).
struct PixelNoiseBound {
  PixelNoiseBound(const sensor::DepthNoiseModel& noise, double sigmas)
      : a(static_cast<float>(noise.constant_m)),
        b(static_cast<float>(noise.linear)),
        q(static_cast<float>(noise.quadratic_per_m)),
        factor(static_cast<float>(sigmas)) {}
  float operator()(float depth) const { return factor * (a + depth * (b + q * depth)); }
  float a, b, q, factor;
};

// Whether the eight labels at p all equal `label`.
inline bool SameEight(const uint16_t* p, uint16_t label) {
  using V8u = uint16_t __attribute__((vector_size(16)));
  V8u v;
  std::memcpy(&v, p, sizeof v);
  const V8u same = v == V8u{label, label, label, label, label, label, label, label};
  uint64_t halves[2];
  std::memcpy(halves, &same, sizeof halves);
  return (halves[0] & halves[1]) == ~uint64_t{0};
}

// A cell's lambda_0 to 1e-8 of itself: far below what its noise decides (and its normal
// within 1e-8 rad), two Newton steps fewer than full precision.
constexpr double kCellEigenTolerance = 1e-4;
// The 4-neighbours of pixel i of a w x h image, -1 where the image ends.
inline void FourNeighbours(int i, int w, int h, int* out) {
  const int u = i % w, v = i / w;
  out[0] = u > 0 ? i - 1 : -1;
  out[1] = u + 1 < w ? i + 1 : -1;
  out[2] = v > 0 ? i - w : -1;
  out[3] = v + 1 < h ? i + w : -1;
}

constexpr double kHullTolerance_m = 2e-4;     // hull vertices closer to a chord are dropped
constexpr double kRayProjectionMinCos = 0.3;  // hull points move along rays steeper than this
// A leftover plane is kept when the RMS of its pixels about it is at most 1.2 sigma of the
// noise model and its normal is within about 75 deg of the ray to its centroid (|cos| at
// least 0.25). One seen more nearly edge-on passes close to the viewpoint, which is what a
// line of pixels or a shadow's edge fits too; it is kept only if its pixels fit it far
// better than the noise (at most 0.6 sigma), and never beyond 87 deg (what true and false
// faces leave on ABW: docs/BENCHMARK.md).
constexpr double kLeftoverMaxRmsSigmas = 1.2;
constexpr double kLeftoverMinViewCos = 0.25;
constexpr double kLeftoverGrazingMaxRmsSigmas = 0.6;
constexpr double kLeftoverGrazingMinViewCos = 0.05;
// A plane of cells seen nearly edge-on (normal more than about 83 deg from the ray to its
// centroid) whose cells scatter about it by more than the noise is the veil of mixed pixels
// along a depth step, not a surface, and is dropped (docs/BENCHMARK.md).
constexpr double kEdgeOnViewCos = 0.12;
constexpr double kEdgeOnMaxRmsSigmas = 1.0;
// Planes whose final pixels come within this many pixels of each other (a 5 x 5 window) are
// merge candidates: a face's pieces can be kept apart by a neck of a pixel or two that a
// neighbouring plane or no plane took.
constexpr int kMeetRadiusPx = 2;
// With fit_interior_pixels, a plane's final fit leaves out its edge pixels when at least this
// share of its pixels are inside it; a thinner plane is fitted to all its pixels.
constexpr double kInteriorFitMinShare = 0.5;

// edge[u] = 1 where pixel u of `row` is in a plane (label not 0) and one of its neighbours
// in `row`, `above` or `below` is not, for 0 < u < width - 1; branch free, for the
// vectorizer (restrict: the flags alias no labels).
void MarkEdges(const uint16_t* __restrict row, const uint16_t* __restrict above,
               const uint16_t* __restrict below, uint8_t* __restrict edge, int width) {
  for (int u = 1; u + 1 < width; ++u) {
    const uint16_t own = row[u];
    edge[u] = (own != 0) &
              ((own != row[u - 1]) | (own != row[u + 1]) | (own != above[u]) | (own != below[u]));
  }
}

// Moment sums of points about a reference point: count, 3 first, 6 second moments (xx, xy,
// xz, yy, yz, zz), in double, or in float for the few pixels of one cell.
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
}  // namespace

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

PlaneDetector::PlaneDetector(const PlaneDetectorConfig& config) : config_(config) {
  ValidateConfig(config_);
  cos_tolerance_ = std::cos(config_.normal_tolerance_rad);
  const double k2 = static_cast<double>(config_.cell_size_px) * config_.cell_size_px;
  full_cell_grid_ = 12.0 / std::max(1.0, k2 - 1.0);  // FitCell's area of a full cell's grid
  sin_tolerance_ = std::sin(config_.normal_tolerance_rad);
}

void PlaneDetector::Prepare(int width, int height) {
  if (width == width_ && height == height_) return;
  width_ = width;
  height_ = height;
  const int k = config_.cell_size_px;
  cells_x_ = (width + k - 1) / k;
  cells_y_ = (height + k - 1) / k;
  const size_t n = static_cast<size_t>(cells_x_) * cells_y_;
  cells_.assign(n, Cell{});
  strip_.assign(static_cast<size_t>(kStripArrays) * width, 0.0f);
  batch_stride_ = static_cast<size_t>(cells_x_) + 1;  // room for one cell of padding
  cell_batch_.assign(kBatchFields * batch_stride_, 0.0);
  batch_cells_.assign(cells_x_, 0);
  cell_region_.assign(n, -1);
  cell_plane_.assign(n, 0);
  padded_plane_.assign(static_cast<size_t>(cells_x_ + 2) * (cells_y_ + 2), 0);
  cell_boundary_.assign(n, 0);
  seed_order_.assign(n, 0);
  queue_.assign(n, 0);
  bucket_start_.assign(kSeedBuckets + 1, 0);
  regions_.reserve(n);
  plane_regions_.reserve(n);
  order_.reserve(n);
  boundary_moments_.reserve(n);
  interior_moments_.reserve(n);
  near_pairs_.reserve(4 * n);
  plane_parent_.reserve(n);
  relabel_.reserve(n + 1);
  edge_row_.assign(static_cast<size_t>(width) + 8, 0);
  const size_t pixels = static_cast<size_t>(width) * height;
  if (PixelStages()) pixel_queue_.assign(pixels, 0);
  if (config_.leftover_min_pixels > 0) {
    pixel_tried_.assign(pixels, 0);
    leftover_seeds_.reserve(pixels / 9 + 1);
    regions_.reserve(n + pixels / config_.leftover_min_pixels + 1);
  }
}

// Stage 1: a plane per cell (paper: "small planes"), judged against the sensor noise.
//
// Sums are taken relative to a reference point of each cell (its centre pixel, or any valid
// one), so single precision keeps millimetre residuals. They are accumulated per image
// column over each strip of k rows, one long branch-free loop across the image width that
// the compiler vectorises; each cell then adds up its k columns.
void PlaneDetector::FitCells(const sensor::OrganizedCloud& cloud) {
  const int k = config_.cell_size_px;
  const size_t w = static_cast<size_t>(width_);
  float* first = &strip_[kFirstColumn * w];
  for (int cx = 0; cx < cells_x_; ++cx) {
    for (int u = cx * k; u < std::min((cx + 1) * k, width_); ++u) first[u] = u == cx * k;
  }
  for (int cy = 0; cy < cells_y_; ++cy) {
    // Full strips of the presets' cell sizes with every loop length known to the compiler.
    const int rows = std::min(k, height_ - cy * k);
    switch (rows == k ? k : 0) {
      case 5:
        FitStrip<5>(cloud, cy);
        break;
      case 8:
        FitStrip<8>(cloud, cy);
        break;
      case 10:
        FitStrip<10>(cloud, cy);
        break;
      default:
        FitStrip<0>(cloud, cy);
    }
  }
}

// One strip of cells: K rows and cells of K columns, or any size for K = 0.
template <int K>
void PlaneDetector::FitStrip(const sensor::OrganizedCloud& cloud, int cy) {
  const int k = K > 0 ? K : config_.cell_size_px;
  const int v0 = cy * k, v1 = std::min(v0 + k, height_);
  const int rows = K > 0 ? K : v1 - v0;
  const float vz = static_cast<float>(viewpoint_m_.z());
  const float jump_ratio = static_cast<float>(config_.depth_jump_ratio);
  const float* xs = cloud.x.data();
  const float* ys = cloud.y.data();
  const float* zs = cloud.z.data();
  const size_t w = static_cast<size_t>(width_);
  float* ref_x = &strip_[kRefX * w];
  float* ref_y = &strip_[kRefY * w];
  float* ref_z = &strip_[kRefZ * w];
  float* jump = &strip_[kJump * w];
  const float* first = &strip_[kFirstColumn * w];
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float min_valid = static_cast<float>(config_.min_valid_fraction);
  // Reference point of each cell of the strip, spread over its columns: the centre pixel,
  // or the first valid one of the centre row or column. A cell with none of those (a cross
  // of invalid pixels through it, so at most (k - 1)^2 of k^2 valid) is not fitted: its NaN
  // reference makes its sums NaN. Empty cells are so found in 2k checks, not k^2.
  for (int cx = 0; cx < cells_x_; ++cx) {
    const int u0 = cx * k, u1 = std::min(u0 + k, width_);
    const size_t centre_row = static_cast<size_t>(v0 + rows / 2) * w;
    size_t ref = centre_row + (u0 + u1) / 2;
    if (!(zs[ref] == zs[ref])) {
      for (int u = u0; u < u1 && !(zs[ref] == zs[ref]); ++u) ref = centre_row + u;
      for (int v = v0; v < v1 && !(zs[ref] == zs[ref]); ++v) {
        ref = static_cast<size_t>(v) * w + (u0 + u1) / 2;
      }
    }
    const bool valid = zs[ref] == zs[ref];
    const float rx = valid ? xs[ref] : nan, ry = valid ? ys[ref] : nan;
    const float rz = valid ? zs[ref] : nan;
    const float threshold = jump_ratio * std::abs(rz - vz);
    if (K > 0 && u1 - u0 == K) {
      for (int j = 0; j < K; ++j) {
        ref_x[u0 + j] = rx, ref_y[u0 + j] = ry, ref_z[u0 + j] = rz, jump[u0 + j] = threshold;
      }
    } else {
      for (int u = u0; u < u1; ++u)
        ref_x[u] = rx, ref_y[u] = ry, ref_z[u] = rz, jump[u] = threshold;
    }
  }
  float* __restrict columns = strip_.data();  // kColumnSums arrays of w
  // Four columns at a time (the compiler's vector types: SSE, NEON) down the strip's rows,
  // the eleven sums in registers, stored once. Invalid (NaN) pixels add zero; any
  // comparison with NaN is false, so they add no jump either.
  const V4f one{1, 1, 1, 1};
  size_t u = 0;
  for (; u + 4 <= w; u += 4) {
    // Four columns without a valid pixel (beyond the sensor's range, say) add nothing.
    V4i any_valid{};
    for (int r = 0; r < rows; ++r) {
      const V4f z = Load4(zs + static_cast<size_t>(v0 + r) * w + u);
      any_valid |= z == z;
    }
    uint64_t halves[2];
    std::memcpy(halves, &any_valid, sizeof halves);
    if ((halves[0] | halves[1]) == 0) {
      for (int a = 0; a < kColumnSums; ++a) std::memset(columns + a * w + u, 0, 16);
      continue;
    }
    const V4f rx = Load4(ref_x + u), ry = Load4(ref_y + u), rz = Load4(ref_z + u);
    const V4f limit = Load4(jump + u);
    const V4f inside = one - Load4(first + u);  // 0 where a cell starts: no left neighbour
    V4f n{}, sx{}, sy{}, sz{}, sxx{}, sxy{}, sxz{}, syy{}, syz{}, szz{}, jumps{};
    V4f above{};
    for (int r = 0; r < rows; ++r) {
      const size_t row = static_cast<size_t>(v0 + r) * w + u;
      const V4f z = Load4(zs + row);
      const V4i valid = z == z;
      const V4f dx = Keep4(Load4(xs + row) - rx, valid);
      const V4f dy = Keep4(Load4(ys + row) - ry, valid);
      const V4f dz = Keep4(z - rz, valid);
      n += Keep4(one, valid);
      sx += dx, sy += dy, sz += dz;
      sxx += dx * dx, sxy += dx * dy, sxz += dx * dz;
      syy += dy * dy, syz += dy * dz, szz += dz * dz;
      // The pixel to the left (for the first block, lane 0 has none: `inside` is 0 there).
      // (Lanes by subscript, which GCC and clang both take; __builtin_shuffle is GCC's only.)
      const V4f left = u > 0 ? Load4(zs + row - 1) : V4f{z[0], z[0], z[1], z[2]};
      jumps += Keep4(inside, Abs4(z - left) > limit);
      if (r > 0) jumps += Keep4(one, Abs4(z - above) > limit);
      above = z;
    }
    const V4f sums[kColumnSums] = {n, sx, sy, sz, sxx, sxy, sxz, syy, syz, szz, jumps};
    for (int a = 0; a < kColumnSums; ++a) std::memcpy(columns + a * w + u, &sums[a], 16);
  }
  for (; u < w; ++u) {  // the last columns, one by one
    float sums[kColumnSums] = {0};
    for (int v = v0; v < v1; ++v) {
      const size_t i = static_cast<size_t>(v) * w + u;
      const float z = zs[i];
      if (!(z == z)) continue;
      const float dx = xs[i] - ref_x[u], dy = ys[i] - ref_y[u], dz = z - ref_z[u];
      sums[0] += 1.0f, sums[1] += dx, sums[2] += dy, sums[3] += dz;
      sums[4] += dx * dx, sums[5] += dx * dy, sums[6] += dx * dz;
      sums[7] += dy * dy, sums[8] += dy * dz, sums[9] += dz * dz;
      if (first[u] == 0.0f && std::abs(z - zs[i - 1]) > jump[u]) sums[10] += 1.0f;
      if (v > v0 && std::abs(z - zs[i - w]) > jump[u]) sums[10] += 1.0f;
    }
    for (int a = 0; a < kColumnSums; ++a) columns[a * w + u] = sums[a];
  }
  int batch = 0;
  for (int cx = 0; cx < cells_x_; ++cx) {
    const int u0 = cx * k, u1 = std::min(u0 + k, width_);
    const float* columns_u0 = strip_.data() + u0;
    const int cols = u1 - u0;
    // The count and the jumps first: a cell that cannot be planar needs no more.
    float sums[kColumnSums] = {0};
    if (K > 0 && cols == K) {
      sums[0] = SumColumns<K>(columns_u0, K);
      sums[10] = SumColumns<K>(columns_u0 + 10 * w, K);
      if (sums[10] == 0.0f && sums[0] >= 3.0f && sums[0] >= min_valid * cols * rows) {
        for (int a = 1; a < 10; ++a) sums[a] = SumColumns<K>(columns_u0 + a * w, K);
      }
    } else {
      for (int a = 0; a < kColumnSums; ++a) sums[a] = SumColumns<0>(columns_u0 + a * w, cols);
    }
    const int cell = cy * cells_x_ + cx;
    if (StartCell(sums, Eigen::Vector3d(ref_x[u0], ref_y[u0], ref_z[u0]), cols, rows, &cells_[cell],
                  batch)) {
      batch_cells_[batch++] = cell;
    }
  }
  SolveCellBatch(batch);
  for (int i = 0; i < batch; ++i) FinishCell(i, &cells_[batch_cells_[i]]);
}

// A cell from its sums: count, 3 first and 6 second moments about `ref`, and the number of
// depth jumps inside it. Whether it can be planar (enough valid pixels, no jump); if so, its
// moments go into the cell and its matrix into slot `slot` of the strip's batch.
bool PlaneDetector::StartCell(const float* sums, const Eigen::Vector3d& ref, int cell_width,
                              int cell_height, Cell* cell, int slot) {
  const int count = static_cast<int>(sums[0]);
  cell->valid = count;
  cell->ref_m = ref.cast<float>();
  cell->planar = false;
  const int pixels = cell_width * cell_height;
  if (sums[10] > 0.0f || count < 3 || count < config_.min_valid_fraction * pixels) return false;
  const double n = count, inv_n = 1.0 / n;  // multiplications: divisions are slow
  const Eigen::Vector3d mean_shift(sums[1] * inv_n, sums[2] * inv_n, sums[3] * inv_n);
  Eigen::Matrix3d scatter;
  scatter << sums[4], sums[5], sums[6], sums[5], sums[7], sums[8], sums[6], sums[8], sums[9];
  scatter -= n * mean_shift * mean_shift.transpose();
  const Eigen::Vector3d mean = ref + mean_shift;
  const double depth = std::abs(mean.z() - viewpoint_m_.z());
  const double limit = config_.planarity_sigmas * Sigma(depth);
  cell->moments.count = n;
  cell->moments.mean = mean;
  cell->moments.scatter = scatter;
  cell->depth = static_cast<float>(depth);
  double* b = cell_batch_.data() + slot;
  const size_t s = batch_stride_;
  b[kBatchM00 * s] = scatter(0, 0) * inv_n, b[kBatchM11 * s] = scatter(1, 1) * inv_n;
  b[kBatchM22 * s] = scatter(2, 2) * inv_n, b[kBatchM01 * s] = scatter(0, 1) * inv_n;
  b[kBatchM12 * s] = scatter(1, 2) * inv_n, b[kBatchM02 * s] = scatter(0, 2) * inv_n;
  b[kCount * s] = n;
  b[kBatchLimit * s] = limit * limit;
  b[kSigma * s] = Sigma(depth);
  // A regular grid of a x b spacing has in-plane variances a^2 (w^2 - 1) / 12 and
  // b^2 (h^2 - 1) / 12, so the area per pixel follows from the two larger eigenvalues.
  const double cw = cell_width, ch = cell_height;
  b[kGrid * s] = cell_width == config_.cell_size_px && cell_height == config_.cell_size_px
                     ? full_cell_grid_
                     : 12.0 / std::sqrt(std::max(1.0, (cw * cw - 1) * (ch * ch - 1)));
  return true;
}

// The eigen-structure of every cell of the batch (SolveEigenBatch), and from it each cell's
// normal tolerance and footprint, two cells at a time.
void PlaneDetector::SolveCellBatch(int count) {
  double* b = cell_batch_.data();
  const size_t s = batch_stride_;
  if (count % 2 == 1) {  // the padding cell's own fields, harmless
    for (int f : {kCount, kSigma, kGrid}) b[f * s + count] = 1.0;
  }
  SolveEigenBatch(b, s, count, kCellNewtonSteps, kCellEigenTolerance);
  const auto load = [&](int field, int i) {
    V2d v;
    std::memcpy(&v, b + field * s + i, sizeof v);
    return v;
  };
  const auto store = [&](int field, int i, V2d v) { std::memcpy(b + field * s + i, &v, sizeof v); };
  const V2d zero{0.0, 0.0};
  const double cap = 0.5 * M_PI - config_.normal_tolerance_rad;
  const V2d cos_tolerance = zero + cos_tolerance_, sin_tolerance = zero + sin_tolerance_;
  for (int i = 0; i < count; i += 2) {
    const V2d middle = load(kBatchLambda1, i), largest = load(kBatchLambda2, i);
    // Normal agreement for a cell: the tolerance widened by three times what the sensor
    // noise alone does to the normal of a cell this small (sigma / sqrt(N lambda_1)), up to
    // pi / 2 in all (a noise-dominated normal: any normal joins). cos(tolerance + widening)
    // by the angle sum and the series to w^12 and w^13 (error below 1e-8 up to pi / 2, far
    // below the float it is stored in).
    const V2d floor = zero + 1e-18;
    const V2d noise = load(kCount, i) * (middle > floor ? middle : floor);
    V2d w = 3.0 * load(kSigma, i) / Sqrt2(noise);
    const auto at_cap = w >= cap;
    w = at_cap ? zero + cap : w;
    const V2d w2 = w * w;
    const V2d cos_w =
        1.0 -
        w2 / 2 *
            (1.0 -
             w2 / 12 * (1.0 - w2 / 30 * (1.0 - w2 / 56 * (1.0 - w2 / 90 * (1.0 - w2 / 132)))));
    const V2d sin_w =
        w *
        (1.0 -
         w2 / 6 *
             (1.0 -
              w2 / 20 * (1.0 - w2 / 42 * (1.0 - w2 / 72 * (1.0 - w2 / 110 * (1.0 - w2 / 156))))));
    const V2d cos_total = cos_tolerance * cos_w - sin_tolerance * sin_w;
    store(kCosTolerance, i, at_cap ? zero : cos_total);
    store(kFootprint, i, load(kGrid, i) * Sqrt2(middle * largest));
  }
}

// A candidate cell once the batch is solved: planar or not, and if so its oriented normal,
// normal tolerance, seed bucket and footprint.
void PlaneDetector::FinishCell(int slot, Cell* cell) const {
  const double* b = cell_batch_.data() + slot;
  const size_t s = batch_stride_;
  const double lambda = b[kBatchLambda0 * s], limit2 = b[kBatchLimit * s];
  const Eigen::Vector3d vector(b[kBatchNx * s], b[kBatchNy * s], b[kBatchNz * s]);
  if (!(lambda <= limit2) || !vector.allFinite()) return;  // NaN lambda fails too
  const Eigen::Vector3d& mean = cell->moments.mean;
  cell->planar = true;
  cell->normal = (vector.dot(viewpoint_m_ - mean) < 0.0 ? -vector : vector).cast<float>();
  cell->cos_tolerance = static_cast<float>(b[kCosTolerance * s]);
  // Its seed bucket: how well it fits, relative to its limit.
  cell->seed_bucket = static_cast<uint8_t>(
      std::clamp(static_cast<int>(kSeedBuckets * lambda / limit2), 0, kSeedBuckets - 1));
  cell->footprint_m2 = static_cast<float>(b[kFootprint * s]);
}

// Stage 2: planar cells grow into planes (paper: adjacent small planes with the same normal
// are integrated), best seeds first, each joining cell agreeing in normal and in distance.
void PlaneDetector::GrowRegions() {
  const size_t n = cells_.size();
  std::fill(cell_region_.begin(), cell_region_.end(), -1);
  regions_.clear();
  // Counting sort of the planar cells by how well they fit, relative to their noise limit.
  std::fill(bucket_start_.begin(), bucket_start_.end(), 0);
  const auto bucket_of = [](const Cell& cell) { return static_cast<int>(cell.seed_bucket); };
  for (size_t i = 0; i < n; ++i) {
    if (cells_[i].planar) ++bucket_start_[bucket_of(cells_[i]) + 1];
  }
  for (int b = 0; b < kSeedBuckets; ++b) bucket_start_[b + 1] += bucket_start_[b];
  int planar = bucket_start_[kSeedBuckets];
  int next[kSeedBuckets];
  std::copy(bucket_start_.begin(), bucket_start_.end() - 1, next);
  for (size_t i = 0; i < n; ++i) {
    if (cells_[i].planar) seed_order_[next[bucket_of(cells_[i])]++] = static_cast<int>(i);
  }

  for (int s = 0; s < planar; ++s) {
    const int seed = seed_order_[s];
    if (cell_region_[seed] >= 0) continue;
    const int id = static_cast<int>(regions_.size());
    regions_.emplace_back();
    Region& region = regions_.back();
    region.parent = id;
    const Cell& seed_cell = cells_[seed];
    region.moments = seed_cell.moments;
    region.normal = seed_cell.normal.cast<double>();
    region.offset = -region.normal.dot(seed_cell.moments.mean);
    region.fitted_count = region.moments.count;
    cell_region_[seed] = id;
    int head = 0, tail = 0;
    queue_[tail++] = seed;
    while (head < tail) {
      const int c = queue_[head++];
      const int cx = c % cells_x_, cy = c / cells_x_;
      const int neighbours[4][2] = {{cx - 1, cy}, {cx + 1, cy}, {cx, cy - 1}, {cx, cy + 1}};
      for (const auto& nb : neighbours) {
        if (nb[0] < 0 || nb[1] < 0 || nb[0] >= cells_x_ || nb[1] >= cells_y_) continue;
        const int j = nb[1] * cells_x_ + nb[0];
        if (cell_region_[j] >= 0 || !cells_[j].planar) continue;
        const Cell& cell = cells_[j];
        const Eigen::Vector3d normal = cell.normal.cast<double>();
        if (normal.dot(region.normal) < cell.cos_tolerance) continue;
        // Distance agreement: the RMS distance of the cell's points from the plane.
        // (Times the count: no division.)
        const double offset = region.normal.dot(cell.moments.mean) + region.offset;
        const double count = cell.moments.count;
        const double square_sum =
            offset * offset * count + region.normal.dot(cell.moments.scatter * region.normal);
        const double limit = config_.merge_distance_sigmas * Sigma(cell.depth);
        if (square_sum > limit * limit * count) continue;
        cell_region_[j] = id;
        region.moments.Merge(cell.moments);
        queue_[tail++] = j;
        // Refit as the region doubles, so a long plane does not drift with its seed's normal.
        if (region.moments.count >= 2.0 * region.fitted_count) {
          Refit(&region);
          region.fitted_count = region.moments.count;
        }
      }
    }
    region.cells = tail;
  }
}

// A region's plane from its moments: the normal alone (no covariance, unlike FitPlane),
// towards the viewpoint. Left as it was, and false, when the points span no plane.
bool PlaneDetector::Refit(Region* region) const {
  const PointMoments& m = region->moments;
  if (m.count < 3.0) return false;
  const SmallestEigenpair eigen = ComputeSmallestEigenpair(m.scatter * (1.0 / m.count));
  if (!eigen.valid) return false;
  region->normal = eigen.vector.dot(viewpoint_m_ - m.mean) < 0.0 ? -eigen.vector : eigen.vector;
  region->offset = -region->normal.dot(m.mean);
  region->mean_square = eigen.smallest;
  return true;
}

PlaneDetector::FitQuality PlaneDetector::Quality(const Region& region) const {
  const Eigen::Vector3d& mean = region.moments.mean;
  const double sigma = Sigma(std::abs(mean.z() - viewpoint_m_.z()));
  return {std::abs(region.normal.dot((viewpoint_m_ - mean).normalized())),
          std::sqrt(region.mean_square) / sigma};
}

bool PlaneDetector::IsVeil(const Region& region) const {
  Region fitted = region;
  if (!Refit(&fitted)) return false;
  const FitQuality quality = Quality(fitted);
  return quality.view_cos < kEdgeOnViewCos && quality.rms_sigmas > kEdgeOnMaxRmsSigmas;
}

int PlaneDetector::FindRoot(int region) {
  while (regions_[region].parent != region) {
    regions_[region].parent = regions_[regions_[region].parent].parent;
    region = regions_[region].parent;
  }
  return region;
}

// Stage 3: adjacent regions that describe the same plane (split by the growing order) merge.
void PlaneDetector::MergeRegions() {
  for (Region& region : regions_) {
    Refit(&region);
  }
  // Two regions are one surface when their normals agree and, where they touch, each
  // boundary cell lies on the other's plane within the noise: a step between parallel
  // faces fails this, a gently bent surface (Kinect depth distortion) passes.
  const auto agree = [this](const Region& a, const Region& b, int cell_a, int cell_b) {
    if (a.normal.dot(b.normal) < cos_tolerance_) return false;
    const auto on_plane = [this](const Region& plane, const Cell& cell) {
      const double d = std::abs(plane.normal.dot(cell.moments.mean) + plane.offset);
      return d <= config_.merge_distance_sigmas * Sigma(cell.depth);
    };
    return on_plane(a, cells_[cell_b]) && on_plane(b, cells_[cell_a]);
  };
  for (int cy = 0; cy < cells_y_; ++cy) {
    for (int cx = 0; cx < cells_x_; ++cx) {
      const int c = cy * cells_x_ + cx;
      if (cell_region_[c] < 0) continue;
      const int neighbours[2] = {cx + 1 < cells_x_ ? c + 1 : -1,
                                 cy + 1 < cells_y_ ? c + cells_x_ : -1};
      for (int j : neighbours) {
        if (j < 0 || cell_region_[j] < 0) continue;
        const int a = FindRoot(cell_region_[c]), b = FindRoot(cell_region_[j]);
        if (a == b || !agree(regions_[a], regions_[b], c, j)) continue;
        const int keep = std::min(a, b), gone = std::max(a, b);
        regions_[gone].parent = keep;
        regions_[keep].moments.Merge(regions_[gone].moments);
        regions_[keep].cells += regions_[gone].cells;
        Refit(&regions_[keep]);
      }
    }
  }
}

// Stage 4: planes of max_noise_cells or fewer cells are noise (paper, Section 6.1).
void PlaneDetector::SelectPlanes() {
  // Each region's pixels (over its planar cells), which also orders the planes: the list is
  // in this order, so the label image is written once, in its final numbering.
  for (Region& region : regions_) region.footprint_sum = 0.0, region.footprint_pixels = 0.0;
  for (size_t c = 0; c < cells_.size(); ++c) {
    if (cell_region_[c] < 0) continue;
    Region& root = regions_[FindRoot(cell_region_[c])];
    root.footprint_sum += cells_[c].valid * static_cast<double>(cells_[c].footprint_m2);
    root.footprint_pixels += cells_[c].valid;
  }
  plane_regions_.clear();
  for (size_t r = 0; r < regions_.size(); ++r) {
    const Region& region = regions_[r];
    if (region.parent == static_cast<int>(r) && region.cells > config_.max_noise_cells &&
        !IsVeil(region)) {
      plane_regions_.push_back(static_cast<int>(r));
    }
  }
  std::sort(plane_regions_.begin(), plane_regions_.end(), [this](int a, int b) {
    const double pa = regions_[a].footprint_pixels, pb = regions_[b].footprint_pixels;
    return pa > pb || (pa == pb && a < b);
  });
  if (plane_regions_.size() > static_cast<size_t>(kMaxPlanes)) plane_regions_.resize(kMaxPlanes);
  selected_planes_ = plane_regions_.size();
  relabel_.assign(regions_.size(), 0);  // region root -> plane index + 1
  for (size_t p = 0; p < plane_regions_.size(); ++p) {
    relabel_[plane_regions_[p]] = static_cast<uint16_t>(p + 1);
  }
  for (size_t c = 0; c < cells_.size(); ++c) {
    cell_plane_[c] = cell_region_[c] >= 0 ? relabel_[FindRoot(cell_region_[c])] : 0;
  }
}

// Stage 5: interior cells give all their pixels to their plane; in cells on a boundary
// (next to another plane or to no plane) each pixel goes to the nearest candidate plane
// among the 3 x 3 neighbouring cells, if it lies within the noise of that plane.
void PlaneDetector::AssignPixels(const sensor::OrganizedCloud& cloud, PlaneDetection* result) {
  const int k = config_.cell_size_px;
  const size_t planes = plane_regions_.size();
  boundary_moments_.assign(planes, PointMoments{});
  near_pairs_.clear();
  uint16_t* labels = result->labels.data();
  const float* xs = cloud.x.data();
  const float* ys = cloud.y.data();
  const float* zs = cloud.z.data();
  const float vz = static_cast<float>(viewpoint_m_.z());
  const PixelNoiseBound within(config_.noise, config_.pixel_distance_sigmas);
  const bool pixel_stages = PixelStages();

  // The moments of one candidate's pixels in a cell, summed about `ref`, into its plane's.
  const auto merge_sums = [this](int label, const Eigen::Vector3f& ref, const float* m) {
    boundary_moments_[label - 1].Merge(MomentsFromSums(m, ref.cast<double>()));
  };
  // The cells' planes with a border of no plane (set in Prepare, never written), so
  // neighbourhoods need no bounds checks.
  const int pw = cells_x_ + 2;
  for (int cy = 0; cy < cells_y_; ++cy) {
    std::copy_n(&cell_plane_[static_cast<size_t>(cy) * cells_x_], cells_x_,
                &padded_plane_[static_cast<size_t>(cy + 1) * pw + 1]);
  }
  for (int cy = 0; cy < cells_y_; ++cy) {
    const int v0 = cy * k, v1 = std::min(v0 + k, height_);
    // Whole valid cells inside one plane, side by side along the strip, are filled as one run.
    int run_label = 0, run_u0 = 0, run_u1 = 0;
    const auto fill_run = [&] {
      if (run_label == 0) return;
      for (int v = v0; v < v1; ++v) {
        std::fill_n(labels + static_cast<size_t>(v) * width_ + run_u0, run_u1 - run_u0,
                    static_cast<uint16_t>(run_label));
      }
      run_label = 0;
    };
    for (int cx = 0; cx < cells_x_; ++cx) {
      const int u0 = cx * k, u1 = std::min(u0 + k, width_);
      const int c = cy * cells_x_ + cx;
      // Candidate planes from the 3 x 3 neighbourhood; most cells have one plane (or none)
      // all around.
      const int* above = &padded_plane_[static_cast<size_t>(cy) * pw + cx];
      const int* here = above + pw;
      const int* below = here + pw;
      const int own = here[1];
      int candidates[9];
      int count = 0;
      if (above[0] == own && above[1] == own && above[2] == own && here[0] == own &&
          here[2] == own && below[0] == own && below[1] == own && below[2] == own) {
        candidates[0] = own;
        count = own > 0;
      } else {
        for (const int* row : {above, here, below}) {
          for (int dx = 0; dx < 3; ++dx) {
            const int p = row[dx];
            if (p == 0) continue;
            bool seen = false;
            for (int i = 0; i < count; ++i) seen = seen || candidates[i] == p;
            if (!seen) candidates[count++] = p;
          }
        }
      }
      // Planes that meet here are candidates for the final coplanarity merge.
      for (int i = 1; i < count; ++i) {
        for (int j = 0; j < i; ++j) {
          near_pairs_.emplace_back(std::min(candidates[i], candidates[j]) - 1,
                                   std::max(candidates[i], candidates[j]) - 1);
        }
      }
      // Decided pixel by pixel: a cell without a plane next to one, and a cell next to
      // another plane (some pixels near the crease may be the other's). A planar cell next
      // only to cells without a plane keeps its pixels: they lie on its plane within the
      // noise, and the neighbours are decided pixel by pixel themselves.
      cell_boundary_[c] = config_.refine_boundaries && count > 0 && (own == 0 || count > 1);
      if (!cell_boundary_[c]) {  // the labels arrive all 0 (Detect clears them)
        if (own == 0) continue;
        const uint16_t label = static_cast<uint16_t>(own);
        if (cells_[c].valid == (v1 - v0) * (u1 - u0)) {  // all valid: one fill per run
          if (run_label == own && run_u1 == u0) {
            run_u1 = u1;
          } else {
            fill_run();
            run_label = own, run_u0 = u0, run_u1 = u1;
          }
          continue;
        }
        for (int v = v0; v < v1; ++v) {
          const size_t row = static_cast<size_t>(v) * width_;
          for (int u = u0; u < u1; ++u) {
            if (zs[row + u] == zs[row + u]) labels[row + u] = label;
          }
        }
        continue;
      }
      if (count == 1) {  // one candidate (most boundary cells): labels and sums in one pass
        const Region& region = regions_[plane_regions_[candidates[0] - 1]];
        const float nx = static_cast<float>(region.normal.x());
        const float ny = static_cast<float>(region.normal.y());
        const float nz = static_cast<float>(region.normal.z());
        const float d = static_cast<float>(region.offset);
        const uint16_t label = static_cast<uint16_t>(candidates[0]);
        Eigen::Vector3f ref = cells_[c].ref_m;  // or, a cell without one, its first pixel
        bool have_ref = ref.x() == ref.x();
        float n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
        for (int v = v0; v < v1; ++v) {
          const size_t row = static_cast<size_t>(v) * width_;
          for (int u = u0; u < u1; ++u) {
            const size_t i = row + u;
            const float z = zs[i];
            if (!(z == z)) continue;
            const float x = xs[i], y = ys[i];
            const float depth = std::abs(z - vz);
            if (!(std::abs(nx * x + ny * y + nz * z + d) < within(depth))) continue;
            labels[i] = label;
            if (!have_ref) ref = Eigen::Vector3f(x, y, z), have_ref = true;
            const float dx = x - ref.x(), dy = y - ref.y(), dz = z - ref.z();
            n += 1, sx += dx, sy += dy, sz += dz;
            sxx += dx * dx, sxy += dx * dy, sxz += dx * dz;
            syy += dy * dy, syz += dy * dz, szz += dz * dz;
          }
        }
        const float sums[10] = {n, sx, sy, sz, sxx, sxy, sxz, syy, syz, szz};
        if (n > 0 && !pixel_stages) merge_sums(label, ref, sums);
        continue;
      }
      // Several candidates: each pixel to the nearest within the noise, its moments (about
      // the cell's reference point, or the first pixel taken) added to that candidate's in
      // three vectors: (n, x, y, z), (xx, xy, xz, yy), (yz, zz, 0, 0).
      float nx_[9], ny_[9], nz_[9], d_[9];
      for (int i = 0; i < count; ++i) {
        const Region& region = regions_[plane_regions_[candidates[i] - 1]];
        nx_[i] = static_cast<float>(region.normal.x());
        ny_[i] = static_cast<float>(region.normal.y());
        nz_[i] = static_cast<float>(region.normal.z());
        d_[i] = static_cast<float>(region.offset);
      }
      V4f acc[9][3] = {};
      Eigen::Vector3f ref = cells_[c].ref_m;
      bool have_ref = ref.x() == ref.x();
      for (int v = v0; v < v1; ++v) {
        const size_t row = static_cast<size_t>(v) * width_;
        for (int u = u0; u < u1; ++u) {
          const size_t i = row + u;
          const float z = zs[i];
          if (!(z == z)) continue;
          const float x = xs[i], y = ys[i];
          const float depth = std::abs(z - vz);
          float best = within(depth);
          int chosen = -1;
          for (int j = 0; j < count; ++j) {
            const float distance = std::abs(nx_[j] * x + ny_[j] * y + nz_[j] * z + d_[j]);
            if (distance < best) best = distance, chosen = j;
          }
          if (chosen < 0) continue;
          labels[i] = static_cast<uint16_t>(candidates[chosen]);
          if (pixel_stages) continue;
          if (!have_ref) ref = Eigen::Vector3f(x, y, z), have_ref = true;
          const float dx = x - ref.x(), dy = y - ref.y(), dz = z - ref.z();
          V4f* sums = acc[chosen];
          sums[0] += V4f{1.0f, dx, dy, dz};
          sums[1] += V4f{dx, dx, dx, dy} * V4f{dx, dy, dz, dy};
          sums[2] += V4f{dy, dz, 0.0f, 0.0f} * V4f{dz, dz, 0.0f, 0.0f};
        }
      }
      if (pixel_stages) continue;
      for (int j = 0; j < count; ++j) {
        float sums[12];
        std::memcpy(sums, acc[j], sizeof sums);
        if (sums[0] > 0) merge_sums(candidates[j], ref, sums);
      }
    }
    fill_run();
  }
}

// Stage 5a: planes grow pixel by pixel into the unlabelled valid pixels beside them, breadth
// first (so a pixel between two planes goes to the nearer in the image), each pixel joining
// the plane of the labelled neighbour it was reached from when it lies on that plane within
// the noise and no depth jump lies between the two.
void PlaneDetector::GrowPixels(const sensor::OrganizedCloud& cloud, PlaneDetection* result) {
  uint16_t* labels = result->labels.data();
  const float* xs = cloud.x.data();
  const float* ys = cloud.y.data();
  const float* zs = cloud.z.data();
  const int w = width_, h = height_;
  const float vz = static_cast<float>(viewpoint_m_.z());
  const float jump_ratio = static_cast<float>(config_.depth_jump_ratio);
  const PixelNoiseBound within(config_.noise, config_.pixel_distance_sigmas);
  const auto unlabelled = [&](int i) { return labels[i] == 0 && zs[i] == zs[i]; };
  int tail = 0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const int i = v * w + u;
      if (labels[i] == 0) continue;
      if ((u > 0 && unlabelled(i - 1)) || (u + 1 < w && unlabelled(i + 1)) ||
          (v > 0 && unlabelled(i - w)) || (v + 1 < h && unlabelled(i + w))) {
        pixel_queue_[tail++] = i;
      }
    }
  }
  for (int head = 0; head < tail; ++head) {
    const int i = pixel_queue_[head];
    const uint16_t label = labels[i];
    const Region& region = regions_[plane_regions_[label - 1]];
    const float nx = static_cast<float>(region.normal.x());
    const float ny = static_cast<float>(region.normal.y());
    const float nz = static_cast<float>(region.normal.z());
    const float d = static_cast<float>(region.offset);
    int neighbours[4];
    FourNeighbours(i, w, h, neighbours);
    for (const int j : neighbours) {
      // (Where planes meet is found from the final labels, in SumLabelledPixels.)
      if (j < 0 || zs[j] != zs[j] || labels[j] != 0) continue;
      const float z = zs[j];
      const float depth = std::abs(z - vz);
      if (std::abs(z - zs[i]) > jump_ratio * depth) continue;
      const float distance = std::abs(nx * xs[j] + ny * ys[j] + nz * z + d);
      if (distance > within(depth)) continue;
      labels[j] = label;
      pixel_queue_[tail++] = j;
    }
  }
}

// Stage 5b: planes in what the cells left unlabelled. Seeds are 5 x 5 windows of unlabelled
// pixels (every third pixel each way) that are planar within the noise, best first; a seed's
// plane grows breadth first through unlabelled pixels within pixel_distance_sigmas of it,
// across no depth jump, refitted each time it doubles. A plane that reaches
// leftover_min_pixels is kept; the pixels of one that does not are freed again and seed no
// other.
void PlaneDetector::FindLeftoverPlanes(const sensor::OrganizedCloud& cloud,
                                       PlaneDetection* result) {
  constexpr int kHalfWindow = 2, kSeedStep = 3, kMinWindowPixels = 20;
  uint16_t* labels = result->labels.data();
  const float* xs = cloud.x.data();
  const float* ys = cloud.y.data();
  const float* zs = cloud.z.data();
  const int w = width_, h = height_;
  const double vz = viewpoint_m_.z();
  const double jump_ratio = config_.depth_jump_ratio;
  const auto point = [&](int i) { return Eigen::Vector3d(xs[i], ys[i], zs[i]); };
  const auto free_pixel = [&](int i) { return labels[i] == 0 && zs[i] == zs[i]; };
  const auto no_jump = [&](int i, int j) {
    return std::abs(zs[j] - zs[i]) <= jump_ratio * std::abs(zs[i] - vz);
  };
  // The moments of a seed window's free pixels that no depth jump separates from its centre.
  const auto window_moments = [&](int i) {
    PointMoments m;
    const int u = i % w, v = i / w;
    for (int dv = -kHalfWindow; dv <= kHalfWindow; ++dv) {
      for (int du = -kHalfWindow; du <= kHalfWindow; ++du) {
        const int j = (v + dv) * w + u + du;
        if (free_pixel(j) && no_jump(i, j)) m.Add(point(j));
      }
    }
    return m;
  };
  leftover_seeds_.clear();
  for (int v = kHalfWindow; v + kHalfWindow < h; v += kSeedStep) {
    for (int u = kHalfWindow; u + kHalfWindow < w; u += kSeedStep) {
      const int i = v * w + u;
      if (!free_pixel(i)) continue;
      const PointMoments m = window_moments(i);
      if (m.count < kMinWindowPixels) continue;
      const double limit = config_.planarity_sigmas * Sigma(std::abs(m.mean.z() - vz));
      const SmallestEigenpair eigen =
          ComputeSmallestEigenpair(m.scatter / m.count, limit * limit, 16);
      if (!eigen.valid || eigen.smallest > limit * limit) continue;
      leftover_seeds_.emplace_back(static_cast<float>(eigen.smallest / (limit * limit)), i);
    }
  }
  std::sort(leftover_seeds_.begin(), leftover_seeds_.end());
  std::fill(pixel_tried_.begin(), pixel_tried_.end(), 0);
  const double factor = config_.pixel_distance_sigmas;
  for (const auto& [score, seed] : leftover_seeds_) {
    if (!free_pixel(seed) || pixel_tried_[seed]) continue;
    if (plane_regions_.size() >= static_cast<size_t>(kMaxPlanes)) break;
    const uint16_t label = static_cast<uint16_t>(plane_regions_.size() + 1);
    Region region;  // the seed window's plane, then the grown plane's
    region.moments = window_moments(seed);
    if (!Refit(&region)) continue;
    region.moments = PointMoments{};
    int tail = 0;
    const auto try_join = [&](int j) {
      const Eigen::Vector3d p = point(j);
      if (std::abs(region.normal.dot(p) + region.offset) > factor * Sigma(std::abs(p.z() - vz))) {
        return;
      }
      labels[j] = label;
      region.moments.Add(p);
      pixel_queue_[tail++] = j;
    };
    try_join(seed);
    for (int head = 0; head < tail; ++head) {
      const int i = pixel_queue_[head];
      int neighbours[4];
      FourNeighbours(i, w, h, neighbours);
      for (const int j : neighbours) {
        if (j < 0 || zs[j] != zs[j] || labels[j] != 0 || !no_jump(i, j)) continue;
        try_join(j);
      }
      const double count = region.moments.count;
      if (count >= 2.0 * region.fitted_count && count >= kMinWindowPixels) {
        Refit(&region);
        region.fitted_count = count;
      }
    }
    // A plane whose pixels scatter about it by more than the noise is a patch of something
    // else (shadow edges, mixed pixels) that the band of +-pixel_distance_sigmas happened to
    // hold: points spread evenly over a band of +-3 sigma have an RMS of 1.7 sigma. One seen
    // nearly edge-on must fit far better than that (kLeftoverGrazingMaxRmsSigmas).
    const auto fits = [&]() {
      if (tail < config_.leftover_min_pixels || !Refit(&region)) return false;
      const FitQuality quality = Quality(region);
      if (quality.view_cos >= kLeftoverMinViewCos) {
        return quality.rms_sigmas <= kLeftoverMaxRmsSigmas;
      }
      return quality.view_cos >= kLeftoverGrazingMinViewCos &&
             quality.rms_sigmas <= kLeftoverGrazingMaxRmsSigmas;
    };
    if (!fits()) {
      for (int k = 0; k < tail; ++k) labels[pixel_queue_[k]] = 0, pixel_tried_[pixel_queue_[k]] = 1;
      pixel_tried_[seed] = 1;
      continue;
    }
    // Kept: a plane of its own, with the mean surface area of its pixels.
    double area = 0.0;
    int area_pixels = 0;
    for (int k = 0; k < tail; ++k) {
      const int i = pixel_queue_[k];
      if (i % w + 1 >= w || i / w + 1 >= h || labels[i + 1] != label || labels[i + w] != label) {
        continue;
      }
      area += (point(i + 1) - point(i)).cross(point(i + w) - point(i)).norm();
      ++area_pixels;
    }
    // (Its moments are summed again from the labels, with every plane's, in FinishPlanes.)
    region.fitted_count = region.moments.count;
    region.cells = 0;
    region.parent = static_cast<int>(regions_.size());
    region.footprint_pixels = tail;
    region.footprint_sum = area_pixels > 0 ? tail * area / area_pixels : 0.0;
    plane_regions_.push_back(static_cast<int>(regions_.size()));
    regions_.push_back(region);
  }
}

// Stage 5c: where two planes' pixels meet, a pixel nearer the other plane moves to it, and
// its neighbours are looked at again; so a boundary settles on the crease, wherever growing
// first put it. Each move brings a pixel strictly nearer its plane, so this ends.
void PlaneDetector::ContestBoundaries(const sensor::OrganizedCloud& cloud, PlaneDetection* result) {
  uint16_t* labels = result->labels.data();
  const float* xs = cloud.x.data();
  const float* ys = cloud.y.data();
  const float* zs = cloud.z.data();
  const int w = width_, h = height_;
  const size_t planes = plane_regions_.size();
  contest_planes_.resize(4 * planes);
  for (size_t p = 0; p < planes; ++p) {
    const Region& region = regions_[plane_regions_[p]];
    float* plane = &contest_planes_[4 * p];
    plane[0] = static_cast<float>(region.normal.x());
    plane[1] = static_cast<float>(region.normal.y());
    plane[2] = static_cast<float>(region.normal.z());
    plane[3] = static_cast<float>(region.offset);
  }
  const auto distance = [&](int i, int label) {
    const float* plane = &contest_planes_[4 * (label - 1)];
    return std::abs(plane[0] * xs[i] + plane[1] * ys[i] + plane[2] * zs[i] + plane[3]);
  };
  const auto on_boundary = [&](int i) {
    const uint16_t l = labels[i];
    const int u = i % w, v = i / w;
    return (u > 0 && labels[i - 1] != l && labels[i - 1] != 0) ||
           (u + 1 < w && labels[i + 1] != l && labels[i + 1] != 0) ||
           (v > 0 && labels[i - w] != l && labels[i - w] != 0) ||
           (v + 1 < h && labels[i + w] != l && labels[i + w] != 0);
  };
  int tail = 0;
  const int n = w * h;
  for (int i = 0; i < n; ++i) {
    if (labels[i] != 0 && on_boundary(i)) pixel_queue_[tail++] = i;
  }
  // A ring buffer: a pixel may come back once its neighbour moved.
  int head = 0, queued = tail;
  tail %= n;
  while (queued > 0) {
    const int i = pixel_queue_[head];
    head = (head + 1) % n;
    --queued;
    const uint16_t own = labels[i];
    int neighbours[4];
    FourNeighbours(i, w, h, neighbours);
    float best = distance(i, own);
    uint16_t chosen = own;
    for (const int j : neighbours) {
      if (j < 0 || labels[j] == 0 || labels[j] == chosen) continue;
      const float d = distance(i, labels[j]);
      if (d < best) best = d, chosen = labels[j];
    }
    if (chosen == own) continue;
    labels[i] = chosen;
    for (const int j : neighbours) {
      if (j < 0 || labels[j] != own || queued >= n) continue;
      pixel_queue_[tail] = j;
      tail = (tail + 1) % n;
      ++queued;
    }
  }
}

// Records, as merge candidates, the plane of pixel (u, v) and the planes with pixels within
// kMeetRadiusPx after it in scan order (the later half of the window: scanned from every
// boundary pixel, that finds every pair, since the path from a pixel to one near it, along
// the row and then down, crosses its plane's boundary at a pixel that has it later too).
// Without allocating: the list is made unique when it fills.
void PlaneDetector::RecordPlanesNear(const uint16_t* labels, int u, int v) {
  const size_t w = static_cast<size_t>(width_);
  const uint16_t own = labels[static_cast<size_t>(v) * w + u];
  const int u0 = std::max(0, u - kMeetRadiusPx), u1 = std::min(width_ - 1, u + kMeetRadiusPx);
  const int v1 = std::min(height_ - 1, v + kMeetRadiusPx);
  uint16_t last = own;  // most windows hold one other plane, many times
  for (int y = v; y <= v1; ++y) {
    for (int x = y == v ? u + 1 : u0; x <= u1; ++x) {
      const uint16_t other = labels[static_cast<size_t>(y) * w + x];
      if (other == 0 || other == own || other == last) continue;
      last = other;
      const std::pair<int, int> pair(std::min(own, other) - 1, std::max(own, other) - 1);
      if (!near_pairs_.empty() && near_pairs_.back() == pair) continue;
      if (near_pairs_.size() == near_pairs_.capacity()) {
        std::sort(near_pairs_.begin(), near_pairs_.end());
        near_pairs_.erase(std::unique(near_pairs_.begin(), near_pairs_.end()), near_pairs_.end());
      }
      near_pairs_.push_back(pair);
    }
  }
}

// Each plane's moments from the pixels labelled with it, into boundary_moments_: per plane
// sums about a point of the plane (in double precision), then the moments once.
void PlaneDetector::SumLabelledPixels(const sensor::OrganizedCloud& cloud,
                                      const PlaneDetection& result) {
  const size_t planes = plane_regions_.size();
  label_sums_.assign(kMomentSums * planes, 0.0);
  label_refs_.resize(planes);
  for (size_t p = 0; p < planes; ++p) label_refs_[p] = regions_[plane_regions_[p]].moments.mean;
  const uint16_t* labels = result.labels.data();
  for (size_t i = 0; i < result.labels.size(); ++i) {
    if (labels[i] == 0) continue;
    const size_t p = labels[i] - 1;
    const Eigen::Vector3d& ref = label_refs_[p];
    AddToSums(&label_sums_[kMomentSums * p], cloud.x[i] - ref.x(), cloud.y[i] - ref.y(),
              cloud.z[i] - ref.z());
  }
  boundary_moments_.resize(planes);
  for (size_t p = 0; p < planes; ++p) {
    boundary_moments_[p] = MomentsFromSums(&label_sums_[kMomentSums * p], label_refs_[p]);
  }
}

// A pixel is on the edge of its plane when one of its 4-neighbours is not in it (another
// plane, no plane, or invalid); the image border is no edge. For the pixel stages, the planes
// near each edge pixel are recorded (RecordPlanesNear); for fit_interior_pixels, each plane's
// moments less those of its edge pixels go into interior_moments_. Rows are compared whole,
// branch free, and most stretches of a row have no edge.
void PlaneDetector::ScanPlaneEdges(const sensor::OrganizedCloud& cloud, const uint16_t* labels) {
  const size_t planes = plane_regions_.size();
  const bool record_near = PixelStages(), sum_edges = config_.fit_interior_pixels;
  if (!record_near && !sum_edges) return;
  label_sums_.assign(kMomentSums * planes, 0.0);
  label_refs_.resize(planes);
  for (size_t p = 0; p < planes; ++p) label_refs_[p] = regions_[plane_regions_[p]].moments.mean;
  const size_t w = static_cast<size_t>(width_);
  const auto on_edge = [&](int u, int v) {
    // Planes whose final pixels come within kMeetRadiusPx of each other are candidates for
    // the final merge: every meeting the pixel stages made (growing, leftover planes, the
    // contest) is found here, once, from the pixels on an edge of their plane.
    if (record_near) RecordPlanesNear(labels, u, v);
    if (!sum_edges) return;
    const size_t i = static_cast<size_t>(v) * w + u, p = labels[i] - 1;
    const Eigen::Vector3d& ref = label_refs_[p];
    AddToSums(&label_sums_[kMomentSums * p], cloud.x[i] - ref.x(), cloud.y[i] - ref.y(),
              cloud.z[i] - ref.z());
  };
  uint8_t* edge = edge_row_.data();  // width_ + 8 flags, the last 8 always 0
  for (int v = 0; v < height_; ++v) {
    const uint16_t* row = labels + static_cast<size_t>(v) * w;
    // A missing row above or below is the row itself: no edge. The loop is branch free, for
    // the vectorizer; most rows have few edges, found eight flags at a time.
    const uint16_t* above = v > 0 ? row - w : row;
    const uint16_t* below = v + 1 < height_ ? row + w : row;
    MarkEdges(row, above, below, edge, width_);
    for (const int u : {0, width_ - 1}) {
      const uint16_t own = row[u];
      edge[u] =
          own != 0 && ((u > 0 && row[u - 1] != own) || (u + 1 < width_ && row[u + 1] != own) ||
                       own != above[u] || own != below[u]);
    }
    for (int u0 = 0; u0 < width_; u0 += 8) {
      uint64_t flags;
      std::memcpy(&flags, edge + u0, sizeof flags);
      for (; flags != 0; flags &= flags - 1) on_edge(u0 + __builtin_ctzll(flags) / 8, v);
    }
  }
  if (!sum_edges) return;
  interior_moments_.resize(planes);
  for (size_t p = 0; p < planes; ++p) {
    interior_moments_[p] = regions_[plane_regions_[p]].moments;
    interior_moments_[p].Remove(MomentsFromSums(&label_sums_[kMomentSums * p], label_refs_[p]));
  }
}

// Stage 6: each plane refitted by least squares to its pixels (with fit_interior_pixels, to
// those off its edge); its extent, area and order.
void PlaneDetector::FinishPlanes(const sensor::OrganizedCloud& cloud, PlaneDetection* result) {
  const size_t planes = plane_regions_.size();
  // Interior cells contribute their moments whole; boundary pixels were summed one by one.
  std::vector<DetectedPlane>& out = result->planes;
  out.resize(planes);
  for (size_t p = 0; p < planes; ++p) {
    const Region& region = regions_[plane_regions_[p]];
    out[p] = DetectedPlane{};
    out[p].cells = region.cells;
  }
  if (PixelStages()) {
    // The pixel stages moved pixels in and out of cells: the moments from the labels, and
    // each pixel the plane's mean footprint.
    SumLabelledPixels(cloud, *result);
    for (size_t p = 0; p < planes; ++p) {
      Region& region = regions_[plane_regions_[p]];
      region.moments = boundary_moments_[p];
      out[p].pixels = static_cast<int>(region.moments.count);
      const double mean_footprint =
          region.footprint_pixels > 0 ? region.footprint_sum / region.footprint_pixels : 0.0;
      out[p].area_m2 = region.moments.count * mean_footprint;
    }
  } else {
    for (size_t p = 0; p < planes; ++p) {
      regions_[plane_regions_[p]].moments = boundary_moments_[p];  // interior cells added below
      out[p].pixels = static_cast<int>(boundary_moments_[p].count);
    }
    // Area: pixels of interior cells take their cell's footprint, boundary pixels the plane's
    // mean footprint.
    for (size_t c = 0; c < cells_.size(); ++c) {
      const int p = cell_plane_[c];
      if (p == 0 || cell_boundary_[c]) continue;
      regions_[plane_regions_[p - 1]].moments.Merge(cells_[c].moments);
      out[p - 1].pixels += cells_[c].valid;
      out[p - 1].area_m2 += cells_[c].valid * static_cast<double>(cells_[c].footprint_m2);
    }
    for (size_t p = 0; p < planes; ++p) {
      const Region& region = regions_[plane_regions_[p]];
      const double mean_footprint =
          region.footprint_pixels > 0 ? region.footprint_sum / region.footprint_pixels : 0.0;
      out[p].area_m2 += boundary_moments_[p].count * mean_footprint;
    }
  }
  ScanPlaneEdges(cloud, result->labels.data());
  const bool merged = MergeCoplanarPlanes(&out);
  for (size_t p = 0; p < planes; ++p) {
    if (plane_parent_[p] != static_cast<int>(p)) {
      out[p].pixels = 0;  // merged into another
      continue;
    }
    const PointMoments& all = regions_[plane_regions_[p]].moments;
    PlaneFit fit;
    if (config_.fit_interior_pixels &&
        interior_moments_[p].count >= kInteriorFitMinShare * all.count) {
      fit = FitPlane(interior_moments_[p], viewpoint_m_);
    }
    const bool from_interior = fit.valid;
    if (!from_interior) fit = FitPlane(all, viewpoint_m_);
    if (!fit.valid) {
      out[p].pixels = 0;
      continue;
    }
    out[p].plane = fit.plane;
    out[p].centroid_m = fit.centroid_m;
    out[p].rms_m = fit.rms_m;
    if (from_interior) {  // the centroid and RMS of all its pixels, about that plane
      out[p].centroid_m = all.mean - fit.plane.SignedDistance(all.mean) * fit.plane.normal;
      out[p].rms_m = std::sqrt(all.MeanSquaredDistance(fit.plane));
    }
    out[p].covariance = fit.covariance;
    out[p].axis_u = fit.eigenvectors.col(2);
    out[p].axis_v = fit.plane.normal.cross(out[p].axis_u);
  }

  // Planes keep the order of SelectPlanes; one that lost every pixel (or its fit) is
  // dropped, and only then are the labels renumbered.
  order_.clear();
  for (size_t p = 0; p < planes; ++p) {
    if (out[p].pixels > 0) order_.push_back(static_cast<int>(p));
  }
  // A merged plane may now outrank others, and the leftover planes come last: largest first.
  bool reordered = false;
  if (merged || planes > selected_planes_) {
    std::sort(order_.begin(), order_.end(), [this](int a, int b) {  // stable: sort allocates
      const double pa = regions_[plane_regions_[a]].footprint_pixels;
      const double pb = regions_[plane_regions_[b]].footprint_pixels;
      return pa > pb || (pa == pb && a < b);
    });
    reordered = true;
  }
  const size_t kept = order_.size();
  const bool renumber = kept != planes || reordered;
  relabel_.assign(planes + 1, 0);
  for (size_t rank = 0; rank < kept; ++rank) {
    relabel_[order_[rank] + 1] = static_cast<uint16_t>(rank + 1);
  }
  for (size_t p = 0; p < planes; ++p) {  // merged planes' pixels go to what they joined
    const int root = plane_parent_[p];
    if (root != static_cast<int>(p)) relabel_[p + 1] = relabel_[root + 1];
  }

  // Each kept plane's leftmost and rightmost pixel in every row, run by run of one label,
  // renumbering each run on the way.
  row_min_.assign(kept * height_, std::numeric_limits<int>::max());
  row_max_.assign(kept * height_, -1);
  uint16_t* labels = result->labels.data();
  for (int v = 0; v < height_; ++v) {
    uint16_t* row = labels + static_cast<size_t>(v) * width_;
    int run_label = 0, run_start = 0;
    for (int u = 0; u <= width_; ++u) {
      // Skip eight at a time while the run goes on (most pixels are inside a run).
      while (u + 8 <= width_ && SameEight(row + u, static_cast<uint16_t>(run_label))) u += 8;
      const int label = u < width_ ? row[u] : 0;
      if (label == run_label) continue;
      const int final_label = renumber ? relabel_[run_label] : run_label;
      if (final_label != run_label) {
        std::fill(row + run_start, row + u, static_cast<uint16_t>(final_label));
      }
      if (final_label > 0) {
        const size_t slot = static_cast<size_t>(final_label - 1) * height_ + v;
        row_min_[slot] = std::min(row_min_[slot], run_start);
        row_max_[slot] = std::max(row_max_[slot], u - 1);
      }
      run_label = label;
      run_start = u;
    }
  }

  // Hulls: first in the image, of the row extremes (already in row order); a plane's image
  // is a projective view of it, which keeps hull vertices; then the vertices' points,
  // projected onto the plane, in its (a, b) coordinates.
  result->hull_points_m.clear();
  for (size_t rank = 0; rank < kept; ++rank) {
    DetectedPlane& plane = out[order_[rank]];
    hull_input_.clear();
    for (int v = 0; v < height_; ++v) {
      const size_t slot = rank * height_ + v;
      if (row_max_[slot] < 0) continue;
      hull_input_.emplace_back(v, row_min_[slot]);
      if (row_max_[slot] != row_min_[slot]) hull_input_.emplace_back(v, row_max_[slot]);
    }
    ConvexHullOfSorted(hull_input_, &hull_output_);  // (row, column), in row order
    hull_input_.clear();
    const double n_dot_c = plane.plane.normal.dot(plane.centroid_m);
    for (const Eigen::Vector2d& pixel : hull_output_) {
      const size_t i = static_cast<size_t>(pixel.x()) * width_ + static_cast<size_t>(pixel.y());
      // Along the pixel's ray onto the plane: an edge pixel whose depth mixes the plane's with
      // the background's (a flying pixel) then lands on the edge instead of outside it. Where
      // the ray grazes the plane, the point's own orthogonal projection.
      Eigen::Vector3d p = cloud.Point(i).cast<double>();
      const double n_dot_p = plane.plane.normal.dot(p);
      if (std::abs(n_dot_p) > kRayProjectionMinCos * p.norm()) p *= n_dot_c / n_dot_p;
      const Eigen::Vector3d offset = p - plane.centroid_m;
      hull_input_.emplace_back(offset.dot(plane.axis_u), offset.dot(plane.axis_v));
    }
    ConvexHull(&hull_input_, &hull_output_, kHullTolerance_m);
    plane.extent = MinAreaRectangle(hull_output_);
    plane.hull_begin = static_cast<int>(result->hull_points_m.size());
    plane.hull_size = static_cast<int>(hull_output_.size());
    for (const Eigen::Vector2d& h : hull_output_) {
      result->hull_points_m.push_back(plane.centroid_m + h.x() * plane.axis_u +
                                      h.y() * plane.axis_v);
    }
  }
  sorted_.clear();
  for (size_t rank = 0; rank < kept; ++rank) sorted_.push_back(out[order_[rank]]);
  out.swap(sorted_);  // both keep their storage for the next frame
}

// Stage 6a: planes that meet (within a 3 x 3 cell neighbourhood, or within kMeetRadiusPx
// pixels in the pixel stages) and are the same plane within the noise, judged on their
// refitted pixels, are merged: normals within the tolerance, and each centroid within
// merge_distance_sigmas times the smaller of the noise model and the larger of the two
// planes' RMS residuals of the other's plane. This joins
// faces that growing split (a scan gap, an edge of noisy cells), which the cell-level merge
// cannot see. Returns whether anything merged; plane_parent_ maps each plane to its root.
bool PlaneDetector::MergeCoplanarPlanes(std::vector<DetectedPlane>* out) {
  const size_t planes = plane_regions_.size();
  plane_parent_.resize(planes);
  for (size_t p = 0; p < planes; ++p) plane_parent_[p] = static_cast<int>(p);
  if (near_pairs_.empty()) return false;
  std::sort(near_pairs_.begin(), near_pairs_.end());
  near_pairs_.erase(std::unique(near_pairs_.begin(), near_pairs_.end()), near_pairs_.end());
  const auto root_of = [this](int p) {
    while (plane_parent_[p] != p) p = plane_parent_[p] = plane_parent_[plane_parent_[p]];
    return p;
  };
  bool merged = false;
  for (const auto& [a, b] : near_pairs_) {
    const int ra = root_of(a), rb = root_of(b);
    if (ra == rb) continue;
    Region& region_a = regions_[plane_regions_[ra]];
    Region& region_b = regions_[plane_regions_[rb]];
    const PlaneFit fa = FitPlane(region_a.moments, viewpoint_m_);
    const PlaneFit fb = FitPlane(region_b.moments, viewpoint_m_);
    if (!fa.valid || !fb.valid || fa.plane.normal.dot(fb.plane.normal) < cos_tolerance_) continue;
    const double depth = std::max(std::abs(fa.centroid_m.z() - viewpoint_m_.z()),
                                  std::abs(fb.centroid_m.z() - viewpoint_m_.z()));
    // The noise model bounds it, and so do the planes' own residuals: a step between
    // parallel faces is far larger than either face's RMS, a split face's pieces are not.
    const double limit =
        config_.merge_distance_sigmas * std::min(Sigma(depth), std::max(fa.rms_m, fb.rms_m));
    if (std::abs(fa.plane.SignedDistance(fb.centroid_m)) > limit ||
        std::abs(fb.plane.SignedDistance(fa.centroid_m)) > limit) {
      continue;
    }
    const int keep = std::min(ra, rb), gone = std::max(ra, rb);
    Region& kept = regions_[plane_regions_[keep]];
    const Region& lost = regions_[plane_regions_[gone]];
    kept.moments.Merge(lost.moments);
    if (config_.fit_interior_pixels) interior_moments_[keep].Merge(interior_moments_[gone]);
    kept.cells += lost.cells;
    kept.footprint_pixels += lost.footprint_pixels;
    kept.footprint_sum += lost.footprint_sum;
    (*out)[keep].pixels += (*out)[gone].pixels;
    (*out)[keep].area_m2 += (*out)[gone].area_m2;
    (*out)[keep].cells += (*out)[gone].cells;
    plane_parent_[gone] = keep;
    merged = true;
  }
  for (size_t p = 0; p < planes; ++p) plane_parent_[p] = root_of(static_cast<int>(p));
  return merged;
}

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
  viewpoint_m_ = cloud.viewpoint_m.cast<double>();
  Prepare(cloud.width, cloud.height);

  FitCells(cloud);
  int valid = 0, planar = 0;
  for (const Cell& cell : cells_) valid += cell.valid, planar += cell.planar;
  result->valid_pixels = valid;
  result->cells = static_cast<int>(cells_.size());
  result->planar_cells = planar;
  if (valid == 0) return;
  result->status = DetectionStatus::kNoPlanes;
  GrowRegions();
  MergeRegions();
  SelectPlanes();
  if (plane_regions_.empty()) return;
  AssignPixels(cloud, result);
  if (config_.grow_pixels) GrowPixels(cloud, result);
  if (config_.leftover_min_pixels > 0) FindLeftoverPlanes(cloud, result);
  if (config_.grow_pixels) ContestBoundaries(cloud, result);
  FinishPlanes(cloud, result);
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
