// Stage 1: a plane per cell (paper: "small planes"), judged against the sensor noise.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "planegrip/core/eigen_batch.hpp"
#include "planegrip/core/vector_registers.hpp"
#include "stages.hpp"

namespace planegrip::perception::detector {

namespace {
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
// A cell's lambda_0 to 1e-8 of itself: far below what its noise decides (and its normal
// within 1e-8 rad), two Newton steps fewer than full precision.
constexpr double kCellEigenTolerance = 1e-4;
// A cell's sum of one array over its columns: K of them, or `columns` for K = 0.
template <int K>
inline float SumColumns(const float* column, int columns) {
  float sum = 0.0f;
  for (int u = 0; u < (K > 0 ? K : columns); ++u) sum += column[u];
  return sum;
}
}  // namespace

CellFitter::CellFitter(const PlaneDetectorConfig& config) {
  normal_tolerance_rad_ = config.normal_tolerance_rad;
  cos_tolerance_ = std::cos(config.normal_tolerance_rad);
  sin_tolerance_ = std::sin(config.normal_tolerance_rad);
  const double k2 = static_cast<double>(config.cell_size_px) * config.cell_size_px;
  full_cell_grid_ = 12.0 / std::max(1.0, k2 - 1.0);  // StartCell's area of a full cell's grid
}

void CellFitter::Prepare(const Frame& frame, Cells* out) {
  const int k = frame.config.cell_size_px;
  out->size_px = k;
  out->cells_x = (frame.width + k - 1) / k;
  out->cells_y = (frame.height + k - 1) / k;
  const size_t n = static_cast<size_t>(out->cells_x) * out->cells_y;
  if (out->cells.size() != n) out->cells.assign(n, Cell{});
  if (frame.width == width_ && frame.height == height_) return;
  width_ = frame.width;
  height_ = frame.height;
  strip_.assign(static_cast<size_t>(kStripArrays) * width_, 0.0f);
  batch_stride_ = static_cast<size_t>(out->cells_x) + 1;  // room for one cell of padding
  batch_.assign(kBatchFields * batch_stride_, 0.0);
  batch_cells_.assign(out->cells_x, 0);
  float* first = &strip_[kFirstColumn * static_cast<size_t>(width_)];
  for (int cx = 0; cx < out->cells_x; ++cx) {
    for (int u = cx * k; u < std::min((cx + 1) * k, width_); ++u) first[u] = u == cx * k;
  }
}

// Sums are taken relative to a reference point of each cell (its centre pixel, or any valid
// one), so single precision keeps millimetre residuals. They are accumulated per image
// column over each strip of k rows, one long branch-free loop across the image width that
// the compiler vectorises; each cell then adds up its k columns.
void CellFitter::Fit(const Frame& frame, Cells* out) {
  Prepare(frame, out);
  const int k = out->size_px;
  for (int cy = 0; cy < out->cells_y; ++cy) {
    // Full strips of the presets' cell sizes with every loop length known to the compiler.
    const int rows = std::min(k, height_ - cy * k);
    switch (rows == k ? k : 0) {
      case 5:
        FitStrip<5>(frame, cy, out);
        break;
      case 8:
        FitStrip<8>(frame, cy, out);
        break;
      case 10:
        FitStrip<10>(frame, cy, out);
        break;
      default:
        FitStrip<0>(frame, cy, out);
    }
  }
  out->valid_pixels = 0;
  out->planar_cells = 0;
  for (const Cell& cell : out->cells)
    out->valid_pixels += cell.valid, out->planar_cells += cell.planar;
}

// One strip of cells: K rows and cells of K columns, or any size for K = 0. Each cell's
// reference point, then the sums of every column of the strip, then each cell's sums from its
// columns, and the cells that can be planar solved as a batch.
template <int K>
void CellFitter::FitStrip(const Frame& frame, int cy, Cells* out) {
  const int v0 = cy * (K > 0 ? K : out->size_px);
  SetReferences<K>(frame, v0, out->size_px, out->cells_x);
  SumStripColumns<K>(frame, v0, out->size_px);
  const int k = K > 0 ? K : out->size_px;
  const int cells_x = out->cells_x;
  const int v1 = std::min(v0 + k, height_);
  const int rows = K > 0 ? K : v1 - v0;
  const size_t w = static_cast<size_t>(width_);
  const float* ref_x = &strip_[kRefX * w];
  const float* ref_y = &strip_[kRefY * w];
  const float* ref_z = &strip_[kRefZ * w];
  const float min_valid = static_cast<float>(frame.config.min_valid_fraction);
  int batch = 0;
  for (int cx = 0; cx < cells_x; ++cx) {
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
    const int cell = cy * cells_x + cx;
    if (StartCell(frame, sums, Eigen::Vector3d(ref_x[u0], ref_y[u0], ref_z[u0]), cols, rows,
                  &out->cells[cell], batch)) {
      batch_cells_[batch++] = cell;
    }
  }
  SolveBatch(batch);
  for (int i = 0; i < batch; ++i) FinishCell(frame, i, &out->cells[batch_cells_[i]]);
}

// The reference point of each cell of the strip from row v0, spread over its columns (with
// the cell's depth-jump threshold): the centre pixel, or the first valid one of the centre row
// or column. A cell with none of those (a cross of invalid pixels through it, so at most
// (k - 1)^2 of k^2 valid) is not fitted: its NaN reference makes its sums NaN. Empty cells are
// so found in 2k checks, not k^2.
template <int K>
void CellFitter::SetReferences(const Frame& frame, int v0, int size_px, int cells_x) {
  const int k = K > 0 ? K : size_px;
  const int v1 = std::min(v0 + k, height_);
  const int rows = K > 0 ? K : v1 - v0;
  const float* xs = frame.cloud.x.data();
  const float* ys = frame.cloud.y.data();
  const float* zs = frame.cloud.z.data();
  const size_t w = static_cast<size_t>(width_);
  float* ref_x = &strip_[kRefX * w];
  float* ref_y = &strip_[kRefY * w];
  float* ref_z = &strip_[kRefZ * w];
  float* jump = &strip_[kJump * w];
  const DepthJump jump_from(frame);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int cx = 0; cx < cells_x; ++cx) {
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
    const float threshold = jump_from.Limit(rz);
    if (K > 0 && u1 - u0 == K) {
      for (int j = 0; j < K; ++j) {
        ref_x[u0 + j] = rx, ref_y[u0 + j] = ry, ref_z[u0 + j] = rz, jump[u0 + j] = threshold;
      }
    } else {
      for (int u = u0; u < u1; ++u)
        ref_x[u] = rx, ref_y[u] = ry, ref_z[u] = rz, jump[u] = threshold;
    }
  }
}

// The sums of every column of the strip from row v0 down its rows, about its cell's reference
// point: count, 3 first and 6 second moments, and the depth jumps to the pixel above and to
// the left within the cell.
template <int K>
void CellFitter::SumStripColumns(const Frame& frame, int v0, int size_px) {
  const int k = K > 0 ? K : size_px;
  const int v1 = std::min(v0 + k, height_);
  const int rows = K > 0 ? K : v1 - v0;
  const float* xs = frame.cloud.x.data();
  const float* ys = frame.cloud.y.data();
  const float* zs = frame.cloud.z.data();
  const size_t w = static_cast<size_t>(width_);
  const float* ref_x = &strip_[kRefX * w];
  const float* ref_y = &strip_[kRefY * w];
  const float* ref_z = &strip_[kRefZ * w];
  const float* jump = &strip_[kJump * w];
  const float* first = &strip_[kFirstColumn * w];
  float* __restrict columns = strip_.data();  // kColumnSums arrays of w
  // Four columns at a time (the compiler's vector types: SSE, NEON) down the strip's rows,
  // the eleven sums in registers, stored once. Invalid (NaN) pixels add zero; any
  // comparison with NaN is false, so they add no jump either.
  const V4f one{1, 1, 1, 1};
  size_t u = 0;
  for (; u + 4 <= w; u += 4) {
    // Four columns without a valid pixel (beyond the sensor's range, say) add nothing; four
    // columns all valid need no masks.
    V4i any_valid{}, all_valid = V4i{} - 1;
    for (int r = 0; r < rows; ++r) {
      const V4f z = Load4(zs + static_cast<size_t>(v0 + r) * w + u);
      any_valid |= z == z;
      all_valid &= z == z;
    }
    if (!Any4(any_valid)) {
      for (int a = 0; a < kColumnSums; ++a) std::memset(columns + a * w + u, 0, 16);
      continue;
    }
    const V4f rx = Load4(ref_x + u), ry = Load4(ref_y + u), rz = Load4(ref_z + u);
    const V4f limit = Load4(jump + u);
    const V4f inside = one - Load4(first + u);  // 0 where a cell starts: no left neighbour
    const auto sum_rows = [&](auto all_valid_tag) {
      constexpr bool kAllValid = decltype(all_valid_tag)::value;
      V4f n{}, sx{}, sy{}, sz{}, sxx{}, sxy{}, sxz{}, syy{}, syz{}, szz{}, jumps{};
      V4f above{};
      for (int r = 0; r < rows; ++r) {
        const size_t row = static_cast<size_t>(v0 + r) * w + u;
        const V4f z = Load4(zs + row);
        V4f dx = Load4(xs + row) - rx, dy = Load4(ys + row) - ry, dz = z - rz;
        if constexpr (!kAllValid) {
          const V4i valid = z == z;
          dx = Keep4(dx, valid), dy = Keep4(dy, valid), dz = Keep4(dz, valid);
          n += Keep4(one, valid);
        }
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
      if constexpr (kAllValid) n = one * static_cast<float>(rows);
      const V4f sums[kColumnSums] = {n, sx, sy, sz, sxx, sxy, sxz, syy, syz, szz, jumps};
      for (int a = 0; a < kColumnSums; ++a) std::memcpy(columns + a * w + u, &sums[a], 16);
    };
    if (Any4(~all_valid)) {
      sum_rows(std::false_type{});
    } else {
      sum_rows(std::true_type{});
    }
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
}

// A cell from its sums: count, 3 first and 6 second moments about `ref`, and the number of
// depth jumps inside it. Whether it can be planar (enough valid pixels, no jump); if so, its
// moments go into the cell and its matrix into slot `slot` of the strip's batch.
bool CellFitter::StartCell(const Frame& frame, const float* sums, const Eigen::Vector3d& ref,
                           int cell_width, int cell_height, Cell* cell, int slot) {
  const int count = static_cast<int>(sums[0]);
  cell->valid = count;
  cell->ref_m = ref.cast<float>();
  cell->planar = false;
  const int pixels = cell_width * cell_height;
  if (sums[10] > 0.0f || count < 3 || count < frame.config.min_valid_fraction * pixels) {
    return false;
  }
  const double n = count, inv_n = 1.0 / n;  // multiplications: divisions are slow
  const Eigen::Vector3d mean_shift(sums[1] * inv_n, sums[2] * inv_n, sums[3] * inv_n);
  Eigen::Matrix3d scatter;
  scatter << sums[4], sums[5], sums[6], sums[5], sums[7], sums[8], sums[6], sums[8], sums[9];
  scatter -= n * mean_shift * mean_shift.transpose();
  const Eigen::Vector3d mean = ref + mean_shift;
  const double depth = frame.Depth(mean);
  const double limit = frame.config.planarity_sigmas * frame.Sigma(depth);
  cell->moments.count = n;
  cell->moments.mean = mean;
  cell->moments.scatter = scatter;
  cell->depth = static_cast<float>(depth);
  double* b = batch_.data() + slot;
  const size_t s = batch_stride_;
  b[kBatchM00 * s] = scatter(0, 0) * inv_n, b[kBatchM11 * s] = scatter(1, 1) * inv_n;
  b[kBatchM22 * s] = scatter(2, 2) * inv_n, b[kBatchM01 * s] = scatter(0, 1) * inv_n;
  b[kBatchM12 * s] = scatter(1, 2) * inv_n, b[kBatchM02 * s] = scatter(0, 2) * inv_n;
  b[kCount * s] = n;
  b[kBatchLimit * s] = limit * limit;
  b[kSigma * s] = frame.Sigma(depth);
  // A regular grid of a x b spacing has in-plane variances a^2 (w^2 - 1) / 12 and
  // b^2 (h^2 - 1) / 12, so the area per pixel follows from the two larger eigenvalues.
  const double cw = cell_width, ch = cell_height;
  b[kGrid * s] = cell_width == frame.config.cell_size_px && cell_height == frame.config.cell_size_px
                     ? full_cell_grid_
                     : 12.0 / std::sqrt(std::max(1.0, (cw * cw - 1) * (ch * ch - 1)));
  return true;
}

// The eigen-structure of every cell of the batch (SolveEigenBatch), and from it each cell's
// normal tolerance and footprint, two cells at a time.
void CellFitter::SolveBatch(int count) {
  double* b = batch_.data();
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
  const double cap = 0.5 * M_PI - normal_tolerance_rad_;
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
void CellFitter::FinishCell(const Frame& frame, int slot, Cell* cell) const {
  const double* b = batch_.data() + slot;
  const size_t s = batch_stride_;
  const double lambda = b[kBatchLambda0 * s], limit2 = b[kBatchLimit * s];
  const Eigen::Vector3d vector(b[kBatchNx * s], b[kBatchNy * s], b[kBatchNz * s]);
  if (!(lambda <= limit2) || !vector.allFinite()) return;  // NaN lambda fails too
  const Eigen::Vector3d& mean = cell->moments.mean;
  cell->planar = true;
  cell->normal = (vector.dot(frame.viewpoint_m - mean) < 0.0 ? -vector : vector).cast<float>();
  cell->cos_tolerance = static_cast<float>(b[kCosTolerance * s]);
  // Its seed bucket: how well it fits, relative to its limit.
  cell->seed_bucket = static_cast<uint8_t>(
      std::clamp(static_cast<int>(kSeedBuckets * lambda / limit2), 0, kSeedBuckets - 1));
  cell->footprint_m2 = static_cast<float>(b[kFootprint * s]);
}

}  // namespace planegrip::perception::detector
