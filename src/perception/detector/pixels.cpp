// Stage 3: pixels. The cells' labels go to their pixels, boundary cells pixel by pixel
// (PixelAssigner); then, where the preset asks for them, the stages that label pixels one by
// one: growing, the leftover planes, and the contest along boundaries (PixelStages).

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "planegrip/core/vector_registers.hpp"
#include "stages.hpp"

namespace planegrip::perception::detector {

namespace {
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
// The contest refits a plane to its interior pixels only when they are at least this share of
// the pixels its fit so far rests on (a thin plane keeps the fit of its cells or seed).
constexpr double kContestMinInteriorShare = 0.5;
}  // namespace

namespace {
// The moment sums of the pixels one plane takes in a cell, about a reference point, four
// lanes side by side (the 10 sums of kMomentSums); Reduce adds the lanes up.
struct LaneSums {
  V4f s[kMomentSums];
  void Clear() {
    for (V4f& sum : s) sum = V4f{};
  }
  void Add(V4i take, V4f dx, V4f dy, V4f dz) {
    dx = Keep4(dx, take), dy = Keep4(dy, take), dz = Keep4(dz, take);
    s[0] += Keep4(V4f{1.0f, 1.0f, 1.0f, 1.0f}, take);
    s[1] += dx, s[2] += dy, s[3] += dz;
    s[4] += dx * dx, s[5] += dx * dy, s[6] += dx * dz, s[7] += dy * dy, s[8] += dy * dz;
    s[9] += dz * dz;
  }
  void Reduce(float* sums) const {
    for (int a = 0; a < kMomentSums; ++a) sums[a] = (s[a][0] + s[a][1]) + (s[a][2] + s[a][3]);
  }
};

// `lanes` floats from p, the rest of four NaN (a cell's last pixels of a row, without reading
// past them).
inline V4f LoadLanes(const float* p, int lanes) {
  float f[4] = {NAN, NAN, NAN, NAN};
  std::memcpy(f, p, sizeof(float) * lanes);
  return Load4(f);
}

// The distinct planes (labels) of a cell's 3 x 3 neighbourhood, given as its rows, into
// `candidates`; how many. Most cells have one plane (or none) all around.
int CandidatePlanes(const int* above, const int* here, const int* below, int* candidates) {
  const int own = here[1];
  if (above[0] == own && above[1] == own && above[2] == own && here[0] == own && here[2] == own &&
      below[0] == own && below[1] == own && below[2] == own) {
    candidates[0] = own;
    return own > 0;
  }
  int count = 0;
  for (const int* row : {above, here, below}) {
    for (int dx = 0; dx < 3; ++dx) {
      const int p = row[dx];
      if (p == 0) continue;
      bool seen = false;
      for (int i = 0; i < count; ++i) seen = seen || candidates[i] == p;
      if (!seen) candidates[count++] = p;
    }
  }
  return count;
}
}  // namespace

// A boundary cell's pixels, four at a time: each goes to the nearest of the `count`
// candidate planes within the noise (pixel_distance_sigmas; none if it is farther from all),
// and with moments_and_rows its moments, about the cell's reference point (or, a cell without
// one, the first pixel taken), are added to its plane's boundary moments, and its row
// extremes extended.
void PixelAssigner::DecideCellPixels(const Frame& frame, const Planes& planes,
                                     const int* candidates, int count, Eigen::Vector3f ref, int u0,
                                     int u1, int v0, int v1, uint16_t* labels,
                                     bool moments_and_rows, CellLabels* out) const {
  const sensor::OrganizedCloud& cloud = frame.cloud;
  const float* xs = cloud.x.data();
  const float* ys = cloud.y.data();
  const float* zs = cloud.z.data();
  const size_t width = static_cast<size_t>(frame.width);
  const PixelNoiseBound bound(frame.config.noise, frame.config.pixel_distance_sigmas);
  const float vz = static_cast<float>(frame.viewpoint_m.z());
  float nx[9], ny[9], nz[9], d[9];
  for (int j = 0; j < count; ++j) {
    const Region& region = planes.regions[candidates[j] - 1];
    nx[j] = static_cast<float>(region.normal.x());
    ny[j] = static_cast<float>(region.normal.y());
    nz[j] = static_cast<float>(region.normal.z());
    d[j] = static_cast<float>(region.offset);
  }
  if (moments_and_rows && !(ref.x() == ref.x())) {  // no reference point: the first pixel taken
    for (int v = v0; v < v1 && !(ref.x() == ref.x()); ++v) {
      for (int u = u0; u < u1; ++u) {
        const size_t i = static_cast<size_t>(v) * width + u;
        const float z = zs[i];
        const float limit = bound(std::abs(z - vz));
        bool taken = false;
        for (int j = 0; j < count; ++j) {
          taken = taken || std::abs(nx[j] * xs[i] + ny[j] * ys[i] + nz[j] * z + d[j]) < limit;
        }
        if (taken) {
          ref = Eigen::Vector3f(xs[i], ys[i], z);
          break;
        }
      }
    }
  }
  const V4f zero{}, vz4 = zero + vz, a = zero + bound.a, b = zero + bound.b;
  const V4f q = zero + bound.q, factor = zero + bound.factor;
  const V4f rx = zero + ref.x(), ry = zero + ref.y(), rz = zero + ref.z();
  const V4f nan4 = zero + NAN;
  const V4i kLane{0, 1, 2, 3};
  const size_t pixels = width * static_cast<size_t>(frame.height);
  LaneSums sums[9];  // (only `count` of them are used: LaneSums is not zeroed by default)
  for (int j = 0; j < count; ++j) sums[j].Clear();
  for (int v = v0; v < v1; ++v) {
    const size_t row = static_cast<size_t>(v) * width;
    int first[9], last[9];  // each candidate's first and last pixel taken in the row
    std::fill_n(first, count, -1);
    for (int u = u0; u < u1; u += 4) {
      const size_t i = row + u;
      const int lanes = std::min(4, u1 - u);
      // Invalid (NaN) pixels are at no distance below the bound, so no plane takes them; nor
      // do the lanes past the cell, made NaN (read from the row beyond it, or, at the end of
      // the image, not read).
      V4f x, y, z;
      if (lanes == 4) {
        x = Load4(xs + i), y = Load4(ys + i), z = Load4(zs + i);
      } else if (i + 4 <= pixels) {
        const V4i inside = kLane < lanes;
        x = Load4(xs + i), y = Load4(ys + i), z = inside ? Load4(zs + i) : nan4;
      } else {
        x = LoadLanes(xs + i, lanes), y = LoadLanes(ys + i, lanes), z = LoadLanes(zs + i, lanes);
      }
      const V4f depth = Abs4(z - vz4);
      V4f best = factor * (a + depth * (b + q * depth));
      V4i chosen = V4i{} - 1;
      for (int j = 0; j < count; ++j) {
        const V4f distance = Abs4(nx[j] * x + ny[j] * y + nz[j] * z + d[j]);
        const V4i nearer = distance < best;
        best = nearer ? distance : best;
        chosen = nearer ? V4i{} + j : chosen;
      }
      for (int l = 0; l < lanes; ++l) {  // the labels arrive 0
        const int j = chosen[l];
        if (j < 0) continue;
        labels[i + l] = static_cast<uint16_t>(candidates[j]);
        first[j] = first[j] < 0 ? u + l : first[j], last[j] = u + l;
      }
      if (!moments_and_rows) continue;
      const V4f dx = x - rx, dy = y - ry, dz = z - rz;
      for (int j = 0; j < count; ++j) sums[j].Add(chosen == j, dx, dy, dz);
    }
    if (!moments_and_rows) continue;
    for (int j = 0; j < count; ++j) {
      if (first[j] >= 0) out->ExtendRow(candidates[j], v, frame.height, first[j], last[j]);
    }
  }
  if (!moments_and_rows) return;
  for (int j = 0; j < count; ++j) {
    float total[kMomentSums];
    sums[j].Reduce(total);
    if (total[0] > 0) {
      out->boundary_moments[candidates[j] - 1].Merge(MomentsFromSums(total, ref.cast<double>()));
    }
  }
}

void PixelAssigner::Run(const Frame& frame, const Cells& grid, const Planes& planes,
                        uint16_t* labels, CellLabels* out) {
  const std::vector<Cell>& cells = grid.cells;
  const int k = grid.size_px, cells_x = grid.cells_x, cells_y = grid.cells_y;
  const int width = frame.width, height = frame.height;
  const size_t padded = static_cast<size_t>(cells_x + 2) * (cells_y + 2);
  if (padded_label_.size() != padded) {
    padded_label_.assign(padded, 0);
    out->boundary.assign(cells.size(), 0);
    out->boundary_moments.reserve(cells.size());
    out->near_pairs.reserve(4 * cells.size());
  }
  out->boundary_moments.assign(planes.regions.size(), PointMoments{});
  out->near_pairs.clear();
  const bool track_rows = !frame.pixel_stages;
  if (track_rows) {
    out->row_min.assign(planes.regions.size() * height, std::numeric_limits<int>::max());
    out->row_max.assign(planes.regions.size() * height, -1);
  }
  const float* zs = frame.cloud.z.data();
  const bool pixel_stages = frame.pixel_stages;
  // The cells' labels with a border of no plane (set when the buffer is made, never
  // written), so neighbourhoods need no bounds checks.
  const int pw = cells_x + 2;
  for (int cy = 0; cy < cells_y; ++cy) {
    std::copy_n(&planes.cell_label[static_cast<size_t>(cy) * cells_x], cells_x,
                &padded_label_[static_cast<size_t>(cy + 1) * pw + 1]);
  }
  for (int cy = 0; cy < cells_y; ++cy) {
    const int v0 = cy * k, v1 = std::min(v0 + k, height);
    // Whole valid cells inside one plane, side by side along the strip, are filled as one run.
    int run_label = 0, run_u0 = 0, run_u1 = 0;
    const auto fill_run = [&] {
      if (run_label == 0) return;
      for (int v = v0; v < v1; ++v) {
        std::fill_n(labels + static_cast<size_t>(v) * width + run_u0, run_u1 - run_u0,
                    static_cast<uint16_t>(run_label));
        if (track_rows) out->ExtendRow(run_label, v, height, run_u0, run_u1 - 1);
      }
      run_label = 0;
    };
    for (int cx = 0; cx < cells_x; ++cx) {
      const int u0 = cx * k, u1 = std::min(u0 + k, width);
      const int c = cy * cells_x + cx;
      // Candidate planes from the 3 x 3 neighbourhood.
      const int* above = &padded_label_[static_cast<size_t>(cy) * pw + cx];
      const int* here = above + pw;
      const int* below = here + pw;
      const int own = here[1];
      int candidates[9];
      const int count = CandidatePlanes(above, here, below, candidates);
      // Planes that meet here are candidates for the final coplanarity merge.
      for (int i = 1; i < count; ++i) {
        for (int j = 0; j < i; ++j) {
          out->near_pairs.emplace_back(std::min(candidates[i], candidates[j]) - 1,
                                       std::max(candidates[i], candidates[j]) - 1);
        }
      }
      // Decided pixel by pixel: a cell without a plane next to one, and a cell next to
      // another plane (some pixels near the crease may be the other's). A planar cell next
      // only to cells without a plane keeps its pixels: they lie on its plane within the
      // noise, and the neighbours are decided pixel by pixel themselves.
      const bool boundary = frame.config.refine_boundaries && count > 0 && (own == 0 || count > 1);
      out->boundary[c] = static_cast<uint8_t>(boundary ? count : 0);
      if (!out->boundary[c]) {  // the labels arrive all 0 (Detect clears them)
        if (own == 0) continue;
        const uint16_t label = static_cast<uint16_t>(own);
        if (cells[c].valid == (v1 - v0) * (u1 - u0)) {  // all valid: one fill per run
          if (run_label == own && run_u1 == u0) {
            run_u1 = u1;
          } else {
            fill_run();
            run_label = own, run_u0 = u0, run_u1 = u1;
          }
          continue;
        }
        for (int v = v0; v < v1; ++v) {
          const size_t row = static_cast<size_t>(v) * width;
          int first = -1, last = -1;
          for (int u = u0; u < u1; ++u) {
            if (!(zs[row + u] == zs[row + u])) continue;
            labels[row + u] = label;
            first = first < 0 ? u : first, last = u;
          }
          if (track_rows && first >= 0) out->ExtendRow(own, v, height, first, last);
        }
        continue;
      }
      if (cells[c].valid == 0) continue;  // nothing to decide
      DecideCellPixels(frame, planes, candidates, count, cells[c].ref_m, u0, u1, v0, v1, labels,
                       !pixel_stages, out);
    }
    fill_run();
  }
}

void PixelStages::Prepare(const Frame& frame) {
  if (frame.width == width_ && frame.height == height_) return;
  width_ = frame.width;
  height_ = frame.height;
  const size_t pixels = static_cast<size_t>(width_) * height_;
  queue_.assign(pixels, 0);
  if (frame.config.leftover_min_pixels > 0) {
    tried_.assign(pixels, 0);
    seeds_.reserve(pixels / 9 + 1);
  }
}

// Breadth first (so a pixel between two planes goes to the nearer in the image), each pixel
// joining the plane of the labelled neighbour it was reached from when it lies on that plane
// within the noise and no depth jump lies between the two.
void PixelStages::Grow(const Frame& frame, const Planes& planes, uint16_t* labels) {
  Prepare(frame);
  const sensor::OrganizedCloud& cloud = frame.cloud;
  const float* xs = cloud.x.data();
  const float* ys = cloud.y.data();
  const float* zs = cloud.z.data();
  const int w = width_, h = height_;
  const float vz = static_cast<float>(frame.viewpoint_m.z());
  const DepthJump jump(frame);
  const PixelNoiseBound within(frame.config.noise, frame.config.pixel_distance_sigmas);
  const auto unlabelled = [&](int i) { return labels[i] == 0 && zs[i] == zs[i]; };
  int tail = 0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const int i = v * w + u;
      if (labels[i] == 0) continue;
      if ((u > 0 && unlabelled(i - 1)) || (u + 1 < w && unlabelled(i + 1)) ||
          (v > 0 && unlabelled(i - w)) || (v + 1 < h && unlabelled(i + w))) {
        queue_[tail++] = i;
      }
    }
  }
  for (int head = 0; head < tail; ++head) {
    const int i = queue_[head];
    const uint16_t label = labels[i];
    const Region& region = planes.regions[label - 1];
    const float nx = static_cast<float>(region.normal.x());
    const float ny = static_cast<float>(region.normal.y());
    const float nz = static_cast<float>(region.normal.z());
    const float d = static_cast<float>(region.offset);
    int neighbours[4];
    FourNeighbours(i, w, h, neighbours);
    for (const int j : neighbours) {
      // (Where planes meet is found from the final labels, in the finish.)
      if (j < 0 || zs[j] != zs[j] || labels[j] != 0) continue;
      const float z = zs[j];
      const float depth = std::abs(z - vz);
      if (jump(zs[i], z)) continue;
      const float distance = std::abs(nx * xs[j] + ny * ys[j] + nz * z + d);
      if (distance > within(depth)) continue;
      labels[j] = label;
      queue_[tail++] = j;
    }
  }
}

namespace {
constexpr int kHalfWindow = 2, kSeedStep = 3, kMinWindowPixels = 20;

// The pixels no plane holds, as the leftover search sees them.
struct FreePixels {
  FreePixels(const Frame& frame, const uint16_t* labels)
      : xs(frame.cloud.x.data()),
        ys(frame.cloud.y.data()),
        zs(frame.cloud.z.data()),
        labels(labels),
        w(frame.width),
        jump(frame) {}
  Eigen::Vector3d Point(int i) const { return Eigen::Vector3d(xs[i], ys[i], zs[i]); }
  bool Free(int i) const { return labels[i] == 0 && zs[i] == zs[i]; }
  bool NoJump(int i, int j) const { return !jump(zs[i], zs[j]); }
  // The moments of a seed window's free pixels that no depth jump separates from its centre.
  PointMoments Window(int i) const {
    PointMoments m;
    const int u = i % w, v = i / w;
    for (int dv = -kHalfWindow; dv <= kHalfWindow; ++dv) {
      for (int du = -kHalfWindow; du <= kHalfWindow; ++du) {
        const int j = (v + dv) * w + u + du;
        if (Free(j) && NoJump(i, j)) m.Add(Point(j));
      }
    }
    return m;
  }

  const float *xs, *ys, *zs;
  const uint16_t* labels;
  int w;
  DepthJump jump;
};

// A grown leftover plane is kept when its pixels fit it within the noise. One whose pixels
// scatter about it by more is a patch of something else (shadow edges, mixed pixels) that the
// band of +-pixel_distance_sigmas happened to hold: points spread evenly over a band of +-3
// sigma have an RMS of 1.7 sigma. One seen nearly edge-on must fit far better than that
// (kLeftoverGrazingMaxRmsSigmas).
bool LeftoverFits(const Frame& frame, int pixels, Region* region) {
  if (pixels < frame.config.leftover_min_pixels || !Refit(frame.viewpoint_m, region)) {
    return false;
  }
  const FitQuality quality = Quality(frame, *region);
  if (quality.view_cos >= kLeftoverMinViewCos) return quality.rms_sigmas <= kLeftoverMaxRmsSigmas;
  return quality.view_cos >= kLeftoverGrazingMinViewCos &&
         quality.rms_sigmas <= kLeftoverGrazingMaxRmsSigmas;
}
}  // namespace

// Seeds are 5 x 5 windows of unlabelled pixels (every third pixel each way) that are planar
// within the noise, into seeds_, best first.
void PixelStages::CollectSeeds(const Frame& frame, const uint16_t* labels) {
  const FreePixels free(frame, labels);
  const int w = width_, h = height_;
  seeds_.clear();
  for (int v = kHalfWindow; v + kHalfWindow < h; v += kSeedStep) {
    for (int u = kHalfWindow; u + kHalfWindow < w; u += kSeedStep) {
      const int i = v * w + u;
      if (!free.Free(i)) continue;
      const PointMoments m = free.Window(i);
      if (m.count < kMinWindowPixels) continue;
      const double limit = frame.config.planarity_sigmas * frame.Sigma(frame.Depth(m.mean));
      const SmallestEigenpair eigen =
          ComputeSmallestEigenpair(m.scatter / m.count, limit * limit, 16);
      if (!eigen.valid || eigen.smallest > limit * limit) continue;
      seeds_.emplace_back(static_cast<float>(eigen.smallest / (limit * limit)), i);
    }
  }
  std::sort(seeds_.begin(), seeds_.end());
}

// A seed's plane grows breadth first through unlabelled pixels within pixel_distance_sigmas
// of it, across no depth jump, refitted each time it doubles. A plane that reaches
// leftover_min_pixels and fits (LeftoverFits) is kept; the pixels of one that does not are
// freed again and seed no other.
void PixelStages::FindLeftover(const Frame& frame, Planes* planes, uint16_t* labels) {
  Prepare(frame);
  CollectSeeds(frame, labels);
  const FreePixels free(frame, labels);
  const int w = width_, h = height_;
  std::fill(tried_.begin(), tried_.end(), 0);
  const double factor = frame.config.pixel_distance_sigmas;
  for (const auto& [score, seed] : seeds_) {
    if (!free.Free(seed) || tried_[seed]) continue;
    if (planes->regions.size() >= static_cast<size_t>(kMaxPlanes)) break;
    const uint16_t label = static_cast<uint16_t>(planes->regions.size() + 1);
    Region region;  // the seed window's plane, then the grown plane's
    region.moments = free.Window(seed);
    if (!Refit(frame.viewpoint_m, &region)) continue;
    region.moments = PointMoments{};
    int tail = 0;
    const auto try_join = [&](int j) {
      const Eigen::Vector3d p = free.Point(j);
      if (std::abs(region.normal.dot(p) + region.offset) > factor * frame.Sigma(frame.Depth(p))) {
        return;
      }
      labels[j] = label;
      region.moments.Add(p);
      queue_[tail++] = j;
    };
    try_join(seed);
    for (int head = 0; head < tail; ++head) {
      const int i = queue_[head];
      int neighbours[4];
      FourNeighbours(i, w, h, neighbours);
      for (const int j : neighbours) {
        if (j < 0 || !free.Free(j) || !free.NoJump(i, j)) continue;
        try_join(j);
      }
      const double count = region.moments.count;
      if (count >= 2.0 * region.fitted_count && count >= kMinWindowPixels) {
        Refit(frame.viewpoint_m, &region);
        region.fitted_count = count;
      }
    }
    if (!LeftoverFits(frame, tail, &region)) {
      for (int k = 0; k < tail; ++k) labels[queue_[k]] = 0, tried_[queue_[k]] = 1;
      tried_[seed] = 1;
      continue;
    }
    // Kept: a plane of its own, with the mean surface area of its pixels.
    double area = 0.0;
    int area_pixels = 0;
    for (int k = 0; k < tail; ++k) {
      const int i = queue_[k];
      if (i % w + 1 >= w || i / w + 1 >= h || labels[i + 1] != label || labels[i + w] != label) {
        continue;
      }
      const Eigen::Vector3d p = free.Point(i);
      area += (free.Point(i + 1) - p).cross(free.Point(i + w) - p).norm();
      ++area_pixels;
    }
    // (Its moments are summed again from the labels, with every plane's, in the finish.)
    region.fitted_count = region.moments.count;
    region.cells = 0;
    region.parent = static_cast<int>(planes->regions.size());
    region.footprint_pixels = tail;
    region.footprint_sum = area_pixels > 0 ? tail * area / area_pixels : 0.0;
    planes->regions.push_back(region);
  }
}

// The planes the contest measures against, into contest_planes_ as floats: each refitted to
// its pixels off its edge as growing and the leftover search left them (an edge pixel has a
// 4-neighbour in another plane, in none or invalid: where a range sensor mixes two
// surfaces). A plane of cells was fitted to its cells alone, and a small one's normal then
// tips the whole crease towards one side; its grown interior holds more of the face and none
// of the mixed pixels. One with fewer interior pixels than half its cells' keeps its fit.
void PixelStages::FitContestPlanes(const Frame& frame, const Planes& planes,
                                   const uint16_t* labels) {
  const float* xs = frame.cloud.x.data();
  const float* ys = frame.cloud.y.data();
  const float* zs = frame.cloud.z.data();
  const int w = width_, h = height_;
  const size_t count = planes.regions.size();
  contest_sums_.assign(kMomentSums * count, 0.0);
  for (int v = 1; v + 1 < h; ++v) {
    const uint16_t* row = labels + static_cast<size_t>(v) * w;
    for (int start = 0; start < w;) {
      const uint16_t l = row[start];
      int end = start + 1;
      while (end < w && row[end] == l) ++end;
      if (l != 0 && end - start >= 3) {
        const Eigen::Vector3d& ref = planes.regions[l - 1].moments.mean;
        const double rx = ref.x(), ry = ref.y(), rz = ref.z();
        double sums[kMomentSums] = {0};
        for (int u = std::max(start + 1, 1); u < std::min(end - 1, w - 1); ++u) {
          if (row[u - w] != l || row[u + w] != l) continue;
          const size_t i = static_cast<size_t>(v) * w + u;
          AddToSums(sums, xs[i] - rx, ys[i] - ry, zs[i] - rz);
        }
        double* plane_sums = &contest_sums_[kMomentSums * (l - 1)];
        for (int a = 0; a < kMomentSums; ++a) plane_sums[a] += sums[a];
      }
      start = end;
    }
  }
  contest_planes_.resize(4 * count);
  for (size_t p = 0; p < count; ++p) {
    Region region = planes.regions[p];
    const PointMoments interior =
        MomentsFromSums(&contest_sums_[kMomentSums * p], region.moments.mean);
    if (interior.count >= kContestMinInteriorShare * region.moments.count) {
      region.moments = interior;
      if (!Refit(frame.viewpoint_m, &region)) region = planes.regions[p];
    }
    float* plane = &contest_planes_[4 * p];
    plane[0] = static_cast<float>(region.normal.x());
    plane[1] = static_cast<float>(region.normal.y());
    plane[2] = static_cast<float>(region.normal.z());
    plane[3] = static_cast<float>(region.offset);
  }
}

// A pixel nearer the other plane (each refitted to its interior pixels first) moves to it, and
// its neighbours are looked at again; so a boundary settles on the crease, wherever growing
// first put it. Each move brings a pixel strictly nearer its plane, so this ends.
void PixelStages::Contest(const Frame& frame, const Planes& planes, uint16_t* labels) {
  Prepare(frame);
  const sensor::OrganizedCloud& cloud = frame.cloud;
  const float* xs = cloud.x.data();
  const float* ys = cloud.y.data();
  const float* zs = cloud.z.data();
  const int w = width_, h = height_;
  FitContestPlanes(frame, planes, labels);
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
    if (labels[i] != 0 && on_boundary(i)) queue_[tail++] = i;
  }
  // A ring buffer: a pixel may come back once its neighbour moved.
  int head = 0, queued = tail;
  tail %= n;
  while (queued > 0) {
    const int i = queue_[head];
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
      queue_[tail] = j;
      tail = (tail + 1) % n;
      ++queued;
    }
  }
}

}  // namespace planegrip::perception::detector
