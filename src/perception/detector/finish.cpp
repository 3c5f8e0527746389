// Stage 4: finishing. Each plane's moments from its pixels, coplanar planes that meet merged,
// each plane refitted, the planes ordered and the labels renumbered, the hulls.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "stages.hpp"

namespace planegrip::perception::detector {

namespace {
constexpr double kHullTolerance_m = 2e-4;     // hull vertices closer to a chord are dropped
constexpr double kRayProjectionMinCos = 0.3;  // hull points move along rays steeper than this
// Planes whose final pixels come within this many pixels of each other (a 5 x 5 window) are
// merge candidates: a face's pieces can be kept apart by a neck of a pixel or two that a
// neighbouring plane or no plane took.
constexpr int kMeetRadiusPx = 2;
// With fit_interior_pixels, a plane's final fit leaves out its edge pixels when at least this
// share of its pixels are inside it; a thinner plane is fitted to all its pixels.
constexpr double kInteriorFitMinShare = 0.5;
// With fit_interior_pixels, a plane of cells with fewer than this share of its pixels off its
// edge is dropped. Its pixels are then not a surface but lines scattered between another
// plane's pixels and dropouts: the scan lines of a face that half fit a second plane, whose
// cells alone passed as planar. A plane that keeps its cells' pixels has far more inside it:
// one lone planar cell of c x c pixels has (c - 2)^2 / c^2 (0.51 for 7 px), and cells that
// touch have more. Over the ABW cross-validation grid the planes of cells below a third lie
// at 0.18-0.31 and the next ones at 0.40 (docs/BENCHMARK.md).
constexpr double kCellPlaneMinInteriorShare = 1.0 / 3.0;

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

double MeanFootprint(const Region& region) {
  return region.footprint_pixels > 0 ? region.footprint_sum / region.footprint_pixels : 0.0;
}
}  // namespace

void PlaneFinisher::Prepare(const Frame& frame, const Cells& cells) {
  const size_t n = cells.cells.size();
  if (frame.width == width_ && frame.height == height_ && n == cell_count_) return;
  width_ = frame.width;
  height_ = frame.height;
  cell_count_ = n;
  order_.reserve(n);
  label_moments_.reserve(n);
  interior_moments_.reserve(n);
  near_pairs_.reserve(4 * n);
  plane_parent_.reserve(n);
  relabel_.reserve(n + 1);
  edge_row_.assign(static_cast<size_t>(width_) + 8, 0);
}

void PlaneFinisher::Run(const Frame& frame, const Cells& cells, const CellLabels& cell_labels,
                        Planes* planes, PlaneDetection* result) {
  Prepare(frame, cells);
  near_pairs_.assign(cell_labels.near_pairs.begin(), cell_labels.near_pairs.end());
  CollectMoments(frame, cells, cell_labels, planes, result);
  ScanPlaneEdges(frame, *planes, result->labels.data());
  const bool merged = MergeCoplanarPlanes(frame, planes, &result->planes);
  FitPlanes(frame, *planes, &result->planes);
  const size_t kept = Renumber(frame, cell_labels, *planes, merged, result);
  WriteHulls(frame, kept, result);
  sorted_.clear();
  for (size_t rank = 0; rank < kept; ++rank) sorted_.push_back(result->planes[order_[rank]]);
  result->planes.swap(sorted_);  // both keep their storage for the next frame
}

// Each plane's moments, pixel count and area. From the cells: interior cells contribute
// their moments and footprints whole, the boundary pixels their moments and the plane's mean
// footprint. With the pixel stages, which moved pixels in and out of cells: the moments from
// the labels, and each pixel the plane's mean footprint.
void PlaneFinisher::CollectMoments(const Frame& frame, const Cells& cells,
                                   const CellLabels& cell_labels, Planes* planes,
                                   PlaneDetection* result) {
  const size_t count = planes->regions.size();
  std::vector<DetectedPlane>& out = result->planes;
  out.resize(count);
  for (size_t p = 0; p < count; ++p) {
    out[p] = DetectedPlane{};
    out[p].cells = planes->regions[p].cells;
  }
  if (frame.pixel_stages) {
    SumLabelledPixels(frame, *planes, result->labels.data(), result->labels.size());
    for (size_t p = 0; p < count; ++p) {
      Region& region = planes->regions[p];
      region.moments = label_moments_[p];
      out[p].pixels = static_cast<int>(region.moments.count);
      out[p].area_m2 = region.moments.count * MeanFootprint(region);
    }
    return;
  }
  // The interior cells' moments summed about a point of their plane (its mean from the
  // regions stage), then merged into the boundary pixels' once: no chain of means and
  // divisions from cell to cell.
  label_sums_.assign(kMomentSums * count, 0.0);
  label_refs_.resize(count);
  for (size_t p = 0; p < count; ++p) label_refs_[p] = planes->regions[p].moments.mean;
  for (size_t c = 0; c < cells.cells.size(); ++c) {
    const int p = planes->cell_label[c];
    if (p == 0 || cell_labels.boundary[c]) continue;
    const Cell& cell = cells.cells[c];
    const double n = cell.moments.count;
    const Eigen::Vector3d d = cell.moments.mean - label_refs_[p - 1];
    const Eigen::Matrix3d& m = cell.moments.scatter;
    double* s = &label_sums_[kMomentSums * (p - 1)];
    s[0] += n, s[1] += n * d.x(), s[2] += n * d.y(), s[3] += n * d.z();
    s[4] += m(0, 0) + n * d.x() * d.x(), s[5] += m(0, 1) + n * d.x() * d.y();
    s[6] += m(0, 2) + n * d.x() * d.z(), s[7] += m(1, 1) + n * d.y() * d.y();
    s[8] += m(1, 2) + n * d.y() * d.z(), s[9] += m(2, 2) + n * d.z() * d.z();
    out[p - 1].pixels += cell.valid;
    out[p - 1].area_m2 += cell.valid * static_cast<double>(cell.footprint_m2);
  }
  for (size_t p = 0; p < count; ++p) {
    Region& region = planes->regions[p];
    region.moments = cell_labels.boundary_moments[p];
    region.moments.Merge(MomentsFromSums(&label_sums_[kMomentSums * p], label_refs_[p]));
    out[p].pixels += static_cast<int>(cell_labels.boundary_moments[p].count);
    out[p].area_m2 += cell_labels.boundary_moments[p].count * MeanFootprint(region);
  }
}

// Each plane's moments from the pixels labelled with it, into label_moments_: per plane sums
// about a point of the plane (in double precision), then the moments once.
void PlaneFinisher::SumLabelledPixels(const Frame& frame, const Planes& planes,
                                      const uint16_t* labels, size_t pixels) {
  const sensor::OrganizedCloud& cloud = frame.cloud;
  const size_t count = planes.regions.size();
  label_sums_.assign(kMomentSums * count, 0.0);
  label_refs_.resize(count);
  for (size_t p = 0; p < count; ++p) label_refs_[p] = planes.regions[p].moments.mean;
  for (size_t i = 0; i < pixels; ++i) {
    if (labels[i] == 0) continue;
    const size_t p = labels[i] - 1;
    const Eigen::Vector3d& ref = label_refs_[p];
    AddToSums(&label_sums_[kMomentSums * p], cloud.x[i] - ref.x(), cloud.y[i] - ref.y(),
              cloud.z[i] - ref.z());
  }
  label_moments_.resize(count);
  for (size_t p = 0; p < count; ++p) {
    label_moments_[p] = MomentsFromSums(&label_sums_[kMomentSums * p], label_refs_[p]);
  }
}

// Records, as merge candidates, the plane of pixel (u, v) and the planes with pixels within
// kMeetRadiusPx after it in scan order (the later half of the window: scanned from every
// boundary pixel, that finds every pair, since the path from a pixel to one near it, along
// the row and then down, crosses its plane's boundary at a pixel that has it later too).
// Without allocating: the list is made unique when it fills.
void PlaneFinisher::RecordPlanesNear(const uint16_t* labels, int u, int v) {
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

// A pixel is on the edge of its plane when one of its 4-neighbours is not in it (another
// plane, no plane, or invalid); the image border is no edge. For the pixel stages, the planes
// near each edge pixel are recorded (RecordPlanesNear); for fit_interior_pixels, each plane's
// moments less those of its edge pixels go into interior_moments_. Rows are compared whole,
// branch free, and most stretches of a row have no edge.
void PlaneFinisher::ScanPlaneEdges(const Frame& frame, const Planes& planes,
                                   const uint16_t* labels) {
  const sensor::OrganizedCloud& cloud = frame.cloud;
  const size_t count = planes.regions.size();
  const bool record_near = frame.pixel_stages, sum_edges = frame.config.fit_interior_pixels;
  if (!record_near && !sum_edges) return;
  label_sums_.assign(kMomentSums * count, 0.0);
  label_refs_.resize(count);
  for (size_t p = 0; p < count; ++p) label_refs_[p] = planes.regions[p].moments.mean;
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
  interior_moments_.resize(count);
  for (size_t p = 0; p < count; ++p) {
    interior_moments_[p] = planes.regions[p].moments;
    interior_moments_[p].Remove(MomentsFromSums(&label_sums_[kMomentSums * p], label_refs_[p]));
  }
}

// Planes that meet (within a 3 x 3 cell neighbourhood, or within kMeetRadiusPx pixels in the
// pixel stages) and are the same plane within the noise, judged on their refitted pixels, are
// merged: normals within the tolerance, and each centroid within merge_distance_sigmas times
// the smaller of the noise model and the larger of the two planes' RMS residuals of the
// other's plane. This joins faces that growing split (a scan gap, an edge of noisy cells),
// which the cell-level merge cannot see. Returns whether anything merged; plane_parent_ maps
// each plane to its root.
bool PlaneFinisher::MergeCoplanarPlanes(const Frame& frame, Planes* planes,
                                        std::vector<DetectedPlane>* out) {
  const size_t count = planes->regions.size();
  const Eigen::Vector3d& viewpoint = frame.viewpoint_m;
  const double cos_tolerance = std::cos(frame.config.normal_tolerance_rad);
  plane_parent_.resize(count);
  for (size_t p = 0; p < count; ++p) plane_parent_[p] = static_cast<int>(p);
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
    const PlaneFit fa = FitPlane(planes->regions[ra].moments, viewpoint);
    const PlaneFit fb = FitPlane(planes->regions[rb].moments, viewpoint);
    if (!fa.valid || !fb.valid || fa.plane.normal.dot(fb.plane.normal) < cos_tolerance) continue;
    const double depth = std::max(frame.Depth(fa.centroid_m), frame.Depth(fb.centroid_m));
    // The noise model bounds it, and so do the planes' own residuals: a step between
    // parallel faces is far larger than either face's RMS, a split face's pieces are not.
    const double limit = frame.config.merge_distance_sigmas *
                         std::min(frame.Sigma(depth), std::max(fa.rms_m, fb.rms_m));
    if (std::abs(fa.plane.SignedDistance(fb.centroid_m)) > limit ||
        std::abs(fb.plane.SignedDistance(fa.centroid_m)) > limit) {
      continue;
    }
    const int keep = std::min(ra, rb), gone = std::max(ra, rb);
    Region& kept = planes->regions[keep];
    const Region& lost = planes->regions[gone];
    kept.moments.Merge(lost.moments);
    if (frame.config.fit_interior_pixels) interior_moments_[keep].Merge(interior_moments_[gone]);
    kept.cells += lost.cells;
    kept.footprint_pixels += lost.footprint_pixels;
    kept.footprint_sum += lost.footprint_sum;
    (*out)[keep].pixels += (*out)[gone].pixels;
    (*out)[keep].area_m2 += (*out)[gone].area_m2;
    (*out)[keep].cells += (*out)[gone].cells;
    plane_parent_[gone] = keep;
    merged = true;
  }
  for (size_t p = 0; p < count; ++p) plane_parent_[p] = root_of(static_cast<int>(p));
  return merged;
}

// Each plane that is its own root refitted by least squares to its pixels (with
// fit_interior_pixels, to those off its edge); one merged into another, one whose points span
// no plane, or (with fit_interior_pixels) a plane of cells whose pixels are nearly all on its
// edge, loses its pixels.
void PlaneFinisher::FitPlanes(const Frame& frame, const Planes& planes,
                              std::vector<DetectedPlane>* out) {
  for (size_t p = 0; p < planes.regions.size(); ++p) {
    DetectedPlane& plane = (*out)[p];
    if (plane_parent_[p] != static_cast<int>(p)) {
      plane.pixels = 0;  // merged into another
      continue;
    }
    const PointMoments& all = planes.regions[p].moments;
    if (frame.config.fit_interior_pixels && p < planes.from_cells &&
        interior_moments_[p].count < kCellPlaneMinInteriorShare * all.count) {
      plane.pixels = 0;  // scattered lines, not a surface
      continue;
    }
    PlaneFit fit;
    if (frame.config.fit_interior_pixels &&
        interior_moments_[p].count >= kInteriorFitMinShare * all.count) {
      fit = FitPlane(interior_moments_[p], frame.viewpoint_m);
    }
    const bool from_interior = fit.valid;
    if (!from_interior) fit = FitPlane(all, frame.viewpoint_m);
    if (!fit.valid) {
      plane.pixels = 0;
      continue;
    }
    plane.plane = fit.plane;
    plane.centroid_m = fit.centroid_m;
    plane.rms_m = fit.rms_m;
    if (from_interior) {  // the centroid and RMS of all its pixels, about that plane
      plane.centroid_m = all.mean - fit.plane.SignedDistance(all.mean) * fit.plane.normal;
      plane.rms_m = std::sqrt(all.MeanSquaredDistance(fit.plane));
    }
    plane.covariance = fit.covariance;
    plane.axis_u = fit.eigenvectors.col(2);
    plane.axis_v = fit.plane.normal.cross(plane.axis_u);
  }
}

// The planes in their final order (order_: rank -> plane), the labels renumbered to it, and
// each kept plane's leftmost and rightmost pixel in every row. Returns how many are kept.
size_t PlaneFinisher::Renumber(const Frame& frame, const CellLabels& cell_labels,
                               const Planes& planes, bool merged, PlaneDetection* result) {
  const size_t count = planes.regions.size();
  const std::vector<DetectedPlane>& out = result->planes;
  // Planes keep the order of the regions stage; one that lost every pixel (or its fit) is
  // dropped, and only then are the labels renumbered.
  order_.clear();
  for (size_t p = 0; p < count; ++p) {
    if (out[p].pixels > 0) order_.push_back(static_cast<int>(p));
  }
  // A merged plane may now outrank others, and the leftover planes come last: largest first.
  bool reordered = false;
  if (merged || count > planes.from_cells) {
    std::sort(order_.begin(), order_.end(), [&planes](int a, int b) {  // stable: sort allocates
      const double pa = planes.regions[a].footprint_pixels;
      const double pb = planes.regions[b].footprint_pixels;
      return pa > pb || (pa == pb && a < b);
    });
    reordered = true;
  }
  const size_t kept = order_.size();
  const bool renumber = kept != count || reordered;
  relabel_.assign(count + 1, 0);
  for (size_t rank = 0; rank < kept; ++rank) {
    relabel_[order_[rank] + 1] = static_cast<uint16_t>(rank + 1);
  }
  for (size_t p = 0; p < count; ++p) {  // merged planes' pixels go to what they joined
    const int root = plane_parent_[p];
    if (root != static_cast<int>(p)) relabel_[p + 1] = relabel_[root + 1];
  }

  const int height = frame.height, width = frame.width;
  row_min_.assign(kept * height, std::numeric_limits<int>::max());
  row_max_.assign(kept * height, -1);
  uint16_t* labels = result->labels.data();
  if (!renumber && !frame.pixel_stages) {  // the labels are as the cells left them
    row_min_ = cell_labels.row_min;
    row_max_ = cell_labels.row_max;
    return kept;
  }
  // Run by run of one label, renumbering each run on the way.
  for (int v = 0; v < height; ++v) {
    uint16_t* row = labels + static_cast<size_t>(v) * width;
    int run_label = 0, run_start = 0;
    for (int u = 0; u <= width; ++u) {
      // Skip eight at a time while the run goes on (most pixels are inside a run).
      while (u + 8 <= width && SameEight(row + u, static_cast<uint16_t>(run_label))) u += 8;
      const int label = u < width ? row[u] : 0;
      if (label == run_label) continue;
      const int final_label = renumber ? relabel_[run_label] : run_label;
      if (final_label != run_label) {
        std::fill(row + run_start, row + u, static_cast<uint16_t>(final_label));
      }
      if (final_label > 0) {
        const size_t slot = static_cast<size_t>(final_label - 1) * height + v;
        row_min_[slot] = std::min(row_min_[slot], run_start);
        row_max_[slot] = std::max(row_max_[slot], u - 1);
      }
      run_label = label;
      run_start = u;
    }
  }
  return kept;
}

// Hulls: first in the image, of the row extremes (already in row order); a plane's image is a
// projective view of it, which keeps hull vertices; then the vertices' points, projected onto
// the plane, in its (a, b) coordinates. And each plane's extent from its hull.
void PlaneFinisher::WriteHulls(const Frame& frame, size_t kept, PlaneDetection* result) {
  const int height = frame.height, width = frame.width;
  result->hull_points_m.clear();
  for (size_t rank = 0; rank < kept; ++rank) {
    DetectedPlane& plane = result->planes[order_[rank]];
    hull_input_.clear();
    for (int v = 0; v < height; ++v) {
      const size_t slot = rank * height + v;
      if (row_max_[slot] < 0) continue;
      hull_input_.emplace_back(v, row_min_[slot]);
      if (row_max_[slot] != row_min_[slot]) hull_input_.emplace_back(v, row_max_[slot]);
    }
    ConvexHullOfSorted(hull_input_, &hull_output_);  // (row, column), in row order
    hull_input_.clear();
    const double n_dot_c = plane.plane.normal.dot(plane.centroid_m);
    for (const Eigen::Vector2d& pixel : hull_output_) {
      const size_t i = static_cast<size_t>(pixel.x()) * width + static_cast<size_t>(pixel.y());
      // Along the pixel's ray onto the plane: an edge pixel whose depth mixes the plane's with
      // the background's (a flying pixel) then lands on the edge instead of outside it. Where
      // the ray grazes the plane, the point's own orthogonal projection.
      Eigen::Vector3d p = frame.cloud.Point(i).cast<double>();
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
}

}  // namespace planegrip::perception::detector
