// Stage 2: planar cells grow into planes (paper: adjacent small planes with the same normal
// are integrated), regions that describe one plane merge, and planes of few cells are noise.

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "stages.hpp"

namespace planegrip::perception::detector {

namespace {
// A plane of cells seen nearly edge-on (normal more than about 83 deg from the ray to its
// centroid) whose cells scatter about it by more than the noise is the veil of mixed pixels
// along a depth step, not a surface, and is dropped (docs/BENCHMARK.md).
constexpr double kEdgeOnViewCos = 0.12;
constexpr double kEdgeOnMaxRmsSigmas = 1.0;

bool IsVeil(const Frame& frame, const Region& region) {
  Region fitted = region;
  if (!Refit(frame.viewpoint_m, &fitted)) return false;
  const FitQuality quality = Quality(frame, fitted);
  return quality.view_cos < kEdgeOnViewCos && quality.rms_sigmas > kEdgeOnMaxRmsSigmas;
}
}  // namespace

bool Refit(const Eigen::Vector3d& viewpoint_m, Region* region) {
  const PointMoments& m = region->moments;
  if (m.count < 3.0) return false;
  const SmallestEigenpair eigen = ComputeSmallestEigenpair(m.scatter * (1.0 / m.count));
  if (!eigen.valid) return false;
  region->normal = eigen.vector.dot(viewpoint_m - m.mean) < 0.0 ? -eigen.vector : eigen.vector;
  region->offset = -region->normal.dot(m.mean);
  region->mean_square = eigen.smallest;
  return true;
}

FitQuality Quality(const Frame& frame, const Region& region) {
  const Eigen::Vector3d& mean = region.moments.mean;
  const double sigma = frame.Sigma(frame.Depth(mean));
  return {std::abs(region.normal.dot((frame.viewpoint_m - mean).normalized())),
          std::sqrt(region.mean_square) / sigma};
}

void RegionGrower::Run(const Frame& frame, const Cells& cells, Planes* out) {
  const size_t n = cells.cells.size();
  if (cell_region_.size() != n) {
    cell_region_.assign(n, -1);
    seed_order_.assign(n, 0);
    queue_.assign(n, 0);
    bucket_start_.assign(kSeedBuckets + 1, 0);
    regions_.reserve(2 * n);  // a crease split adds at most one region per region grown
    kept_.reserve(2 * n);
    split_members_.reserve(n);
    split_side_.reserve(n);
    split_best_side_.reserve(n);
    relabel_.reserve(2 * n);
  }
  Grow(frame, cells);
  Merge(frame, cells);
  if (frame.config.split_creases) SplitCreases(frame, cells);
  Select(frame, cells, out);
}

int RegionGrower::FindRoot(int region) {
  while (regions_[region].parent != region) {
    regions_[region].parent = regions_[regions_[region].parent].parent;
    region = regions_[region].parent;
  }
  return region;
}

// Best seeds first, each joining cell agreeing in normal and in distance.
void RegionGrower::Grow(const Frame& frame, const Cells& grid) {
  const std::vector<Cell>& cells = grid.cells;
  const size_t n = cells.size();
  const int cells_x = grid.cells_x, cells_y = grid.cells_y;
  std::fill(cell_region_.begin(), cell_region_.end(), -1);
  regions_.clear();
  // Counting sort of the planar cells by how well they fit, relative to their noise limit.
  std::fill(bucket_start_.begin(), bucket_start_.end(), 0);
  const auto bucket_of = [](const Cell& cell) { return static_cast<int>(cell.seed_bucket); };
  for (size_t i = 0; i < n; ++i) {
    if (cells[i].planar) ++bucket_start_[bucket_of(cells[i]) + 1];
  }
  for (int b = 0; b < kSeedBuckets; ++b) bucket_start_[b + 1] += bucket_start_[b];
  int planar = bucket_start_[kSeedBuckets];
  int next[kSeedBuckets];
  std::copy(bucket_start_.begin(), bucket_start_.end() - 1, next);
  for (size_t i = 0; i < n; ++i) {
    if (cells[i].planar) seed_order_[next[bucket_of(cells[i])]++] = static_cast<int>(i);
  }

  for (int s = 0; s < planar; ++s) {
    const int seed = seed_order_[s];
    if (cell_region_[seed] >= 0) continue;
    const int id = static_cast<int>(regions_.size());
    regions_.emplace_back();
    Region& region = regions_.back();
    region.parent = id;
    const Cell& seed_cell = cells[seed];
    region.moments = seed_cell.moments;
    region.normal = seed_cell.normal.cast<double>();
    region.offset = -region.normal.dot(seed_cell.moments.mean);
    region.fitted_count = region.moments.count;
    cell_region_[seed] = id;
    int head = 0, tail = 0;
    queue_[tail++] = seed;
    while (head < tail) {
      const int c = queue_[head++];
      const int cx = c % cells_x, cy = c / cells_x;
      const int neighbours[4][2] = {{cx - 1, cy}, {cx + 1, cy}, {cx, cy - 1}, {cx, cy + 1}};
      for (const auto& nb : neighbours) {
        if (nb[0] < 0 || nb[1] < 0 || nb[0] >= cells_x || nb[1] >= cells_y) continue;
        const int j = nb[1] * cells_x + nb[0];
        if (cell_region_[j] >= 0 || !cells[j].planar) continue;
        const Cell& cell = cells[j];
        const Eigen::Vector3d normal = cell.normal.cast<double>();
        if (normal.dot(region.normal) < cell.cos_tolerance) continue;
        // Distance agreement: the RMS distance of the cell's points from the plane.
        // (Times the count: no division.)
        const double offset = region.normal.dot(cell.moments.mean) + region.offset;
        const double count = cell.moments.count;
        const double square_sum =
            offset * offset * count + region.normal.dot(cell.moments.scatter * region.normal);
        const double limit = frame.config.merge_distance_sigmas * frame.Sigma(cell.depth);
        if (square_sum > limit * limit * count) continue;
        cell_region_[j] = id;
        region.moments.Merge(cell.moments);
        queue_[tail++] = j;
        // Refit as the region doubles, so a long plane does not drift with its seed's normal.
        if (region.moments.count >= 2.0 * region.fitted_count) {
          Refit(frame.viewpoint_m, &region);
          region.fitted_count = region.moments.count;
        }
      }
    }
    region.cells = tail;
  }
}

// Adjacent regions that describe the same plane (split by the growing order) merge.
void RegionGrower::Merge(const Frame& frame, const Cells& grid) {
  const std::vector<Cell>& cells = grid.cells;
  const int cells_x = grid.cells_x, cells_y = grid.cells_y;
  const double cos_tolerance = std::cos(frame.config.normal_tolerance_rad);
  for (Region& region : regions_) {
    Refit(frame.viewpoint_m, &region);
  }
  // Two regions are one surface when their normals agree and, where they touch, each
  // boundary cell lies on the other's plane within the noise: a step between parallel
  // faces fails this, a gently bent surface (Kinect depth distortion) passes.
  const auto agree = [&](const Region& a, const Region& b, int cell_a, int cell_b) {
    if (a.normal.dot(b.normal) < cos_tolerance) return false;
    const auto on_plane = [&](const Region& plane, const Cell& cell) {
      const double d = std::abs(plane.normal.dot(cell.moments.mean) + plane.offset);
      return d <= frame.config.merge_distance_sigmas * frame.Sigma(cell.depth);
    };
    return on_plane(a, cells[cell_b]) && on_plane(b, cells[cell_a]);
  };
  for (int cy = 0; cy < cells_y; ++cy) {
    for (int cx = 0; cx < cells_x; ++cx) {
      const int c = cy * cells_x + cx;
      if (cell_region_[c] < 0) continue;
      const int neighbours[2] = {cx + 1 < cells_x ? c + 1 : -1,
                                 cy + 1 < cells_y ? c + cells_x : -1};
      for (int j : neighbours) {
        if (j < 0 || cell_region_[j] < 0) continue;
        const int a = FindRoot(cell_region_[c]), b = FindRoot(cell_region_[j]);
        if (a == b || !agree(regions_[a], regions_[b], c, j)) continue;
        const int keep = std::min(a, b), gone = std::max(a, b);
        regions_[gone].parent = keep;
        regions_[keep].moments.Merge(regions_[gone].moments);
        regions_[keep].cells += regions_[gone].cells;
        Refit(frame.viewpoint_m, &regions_[keep]);
      }
    }
  }
}

// A region grown across a crease (two faces whose normals the small cells' noise cannot
// tell apart: a decagon's sides, 36 deg apart, at 1 % noise) fits its points worse than the
// noise does. Such a region is cut in two by its cells: seeded by the sign of each cell's
// normal along the direction the cells' normals vary most, then each cell to the plane it
// lies nearer, five times; the cut is kept when both parts are planes (more than
// max_noise_cells cells each), their normals differ by more than normal_tolerance_rad, and
// the two fits' pooled mean square is at most split_gain of the one's.
void RegionGrower::SplitCreases(const Frame& frame, const Cells& grid) {
  // Each part is tried again, and so are the new regions (regions_ grows as it goes): a
  // region grown across two creases, three faces, takes two cuts. Every cut leaves both parts
  // more than max_noise_cells cells, so the cuts end.
  for (size_t r = 0; r < regions_.size(); ++r) {
    while (SplitOnce(frame, grid, r)) {
    }
  }
}

// One cut of region r, if it fits its points worse than the noise and two planes fit it
// better (SplitCreases); true when it was cut.
bool RegionGrower::SplitOnce(const Frame& frame, const Cells& grid, size_t r) {
  const std::vector<Cell>& cells = grid.cells;
  const int min_cells = 2 * (frame.config.max_noise_cells + 1);
  std::vector<int>& members = split_members_;
  if (regions_[r].parent != static_cast<int>(r) || regions_[r].cells < min_cells) return false;
  Region& whole = regions_[r];
  Refit(frame.viewpoint_m, &whole);
  if (Quality(frame, whole).rms_sigmas < frame.config.split_rms_sigmas) return false;
  members.clear();
  for (size_t c = 0; c < cells.size(); ++c) {
    if (cell_region_[c] >= 0 && FindRoot(cell_region_[c]) == static_cast<int>(r)) {
      members.push_back(static_cast<int>(c));
    }
  }
  // Three seeds of the cut: by the sign of each cell's normal along the direction the
  // cells' normals vary most, and by the side of each cell's centre along either of the
  // plane's two axes (the region's in-plane spread); the best cut of the three is kept.
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
  for (int c : members) {
    Eigen::Vector3d d = cells[c].normal.cast<double>();
    if (d.dot(whole.normal) < 0.0) d = -d;
    d -= whole.normal;
    spread += d * d.transpose();
  }
  const Eigen::Vector3d varies =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(spread).eigenvectors().col(2);
  const Eigen::Matrix3d axes =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(whole.moments.scatter).eigenvectors();
  std::array<Region, 2> part;
  std::vector<uint8_t>& side = split_side_;
  std::vector<uint8_t>& best_side = split_best_side_;
  side.resize(members.size());
  double best_pooled = std::numeric_limits<double>::infinity();
  std::array<Region, 2> best_part;
  for (int seed = 0; seed < 3; ++seed) {
    for (size_t k = 0; k < members.size(); ++k) {
      const Cell& cell = cells[members[k]];
      if (seed == 0) {
        Eigen::Vector3d d = cell.normal.cast<double>();
        if (d.dot(whole.normal) < 0.0) d = -d;
        side[k] = (d - whole.normal).dot(varies) > 0.0;
      } else {
        side[k] = (cell.moments.mean - whole.moments.mean).dot(axes.col(3 - seed)) > 0.0;
      }
    }
    bool ok = false;
    for (int iteration = 0; iteration < 5; ++iteration) {
      part = {};
      std::array<int, 2> n{0, 0};
      for (size_t k = 0; k < members.size(); ++k) {
        part[side[k]].moments.Merge(cells[members[k]].moments);
        ++n[side[k]];
      }
      ok = n[0] > frame.config.max_noise_cells && n[1] > frame.config.max_noise_cells &&
           Refit(frame.viewpoint_m, &part[0]) && Refit(frame.viewpoint_m, &part[1]);
      if (!ok) break;
      part[0].cells = n[0], part[1].cells = n[1];
      bool moved = false;
      for (size_t k = 0; k < members.size(); ++k) {
        const PointMoments& m = cells[members[k]].moments;
        const auto distance = [&](const Region& p) {
          return m.MeanSquaredDistance(Plane{p.normal, p.offset});
        };
        const uint8_t nearer = distance(part[1]) < distance(part[0]) ? 1 : 0;
        moved = moved || nearer != side[k];
        side[k] = nearer;
      }
      if (!moved) break;
    }
    if (!ok) continue;
    const double pooled = (part[0].mean_square * part[0].moments.count +
                           part[1].mean_square * part[1].moments.count) /
                          (part[0].moments.count + part[1].moments.count);
    if (pooled < best_pooled) best_pooled = pooled, best_part = part, best_side = side;
  }
  if (!std::isfinite(best_pooled)) return false;
  part = best_part;
  side = best_side;
  if (part[0].normal.dot(part[1].normal) > std::cos(frame.config.normal_tolerance_rad) ||
      best_pooled > frame.config.split_gain * whole.mean_square) {
    return false;
  }
  // Keep the first part in r, the second a new region.
  const int added = static_cast<int>(regions_.size());
  for (int k = 0; k < 2; ++k) part[k].parent = k == 0 ? static_cast<int>(r) : added;
  regions_[r] = part[0];
  regions_.push_back(part[1]);
  for (size_t k = 0; k < members.size(); ++k) {
    cell_region_[members[k]] = side[k] == 0 ? static_cast<int>(r) : added;
  }
  return true;
}

// Planes of max_noise_cells or fewer cells are noise (paper, Section 6.1).
void RegionGrower::Select(const Frame& frame, const Cells& grid, Planes* out) {
  const std::vector<Cell>& cells = grid.cells;
  // Each region's pixels (over its planar cells), which also orders the planes: the list is
  // in this order, so the label image is written once, in its final numbering.
  for (Region& region : regions_) region.footprint_sum = 0.0, region.footprint_pixels = 0.0;
  for (size_t c = 0; c < cells.size(); ++c) {
    if (cell_region_[c] < 0) continue;
    Region& root = regions_[FindRoot(cell_region_[c])];
    root.footprint_sum += cells[c].valid * static_cast<double>(cells[c].footprint_m2);
    root.footprint_pixels += cells[c].valid;
  }
  kept_.clear();
  for (size_t r = 0; r < regions_.size(); ++r) {
    const Region& region = regions_[r];
    if (region.parent == static_cast<int>(r) && region.cells > frame.config.max_noise_cells &&
        !IsVeil(frame, region)) {
      kept_.push_back(static_cast<int>(r));
    }
  }
  std::sort(kept_.begin(), kept_.end(), [this](int a, int b) {
    const double pa = regions_[a].footprint_pixels, pb = regions_[b].footprint_pixels;
    return pa > pb || (pa == pb && a < b);
  });
  if (kept_.size() > static_cast<size_t>(kMaxPlanes)) kept_.resize(kMaxPlanes);
  relabel_.assign(regions_.size(), 0);  // region root -> plane index + 1
  out->regions.clear();
  for (size_t p = 0; p < kept_.size(); ++p) {
    relabel_[kept_[p]] = static_cast<uint16_t>(p + 1);
    out->regions.push_back(regions_[kept_[p]]);
  }
  out->from_cells = kept_.size();
  out->cell_label.resize(cells.size());
  for (size_t c = 0; c < cells.size(); ++c) {
    out->cell_label[c] = cell_region_[c] >= 0 ? relabel_[FindRoot(cell_region_[c])] : 0;
  }
}

}  // namespace planegrip::perception::detector
