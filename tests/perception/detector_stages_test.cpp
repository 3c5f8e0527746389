// The plane detector's stages one by one (src/perception/detector/stages.hpp), each fed the
// outputs of the stages before it, on clouds built here: what each stage promises of its
// output, apart from the whole detector's result.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "perception/detector/stages.hpp"
#include "planegrip/perception/plane_detector.hpp"

namespace planegrip::perception::detector {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int kWidth = 120, kHeight = 90;
constexpr double kFocalPx = 100.0;

// A plane n . p + d = 0 of the camera frame (normal towards the camera at the origin).
struct TruePlane {
  Eigen::Vector3d normal;
  double offset;
};

// The ray of pixel (u, v) of a pinhole camera at the origin looking along +Z.
Eigen::Vector3d Ray(int u, int v) {
  return {(u + 0.5 - kWidth / 2.0) / kFocalPx, (v + 0.5 - kHeight / 2.0) / kFocalPx, 1.0};
}

// A cloud of the nearest of `planes` along each pixel's ray (a concave corner for two planes
// facing each other), with Gaussian noise of `noise_m` along the ray; pixels in the box
// [u0, u1) x [v0, v1) of `holes` are invalid. Records which plane each pixel shows.
sensor::OrganizedCloud CloudOf(const std::vector<TruePlane>& planes, double noise_m,
                               std::vector<int>* shown = nullptr,
                               const std::vector<std::array<int, 4>>& holes = {}) {
  sensor::OrganizedCloud cloud;
  cloud.Resize(kWidth, kHeight);
  cloud.viewpoint_m.setZero();
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0.0, noise_m);
  if (shown != nullptr) shown->assign(static_cast<size_t>(kWidth) * kHeight, -1);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      const size_t i = static_cast<size_t>(v) * kWidth + u;
      const Eigen::Vector3d ray = Ray(u, v);
      double nearest = std::numeric_limits<double>::infinity();
      int which = -1;
      for (size_t k = 0; k < planes.size(); ++k) {
        const double t = -planes[k].offset / planes[k].normal.dot(ray);
        if (t > 0 && t < nearest) nearest = t, which = static_cast<int>(k);
      }
      bool hole = false;
      for (const auto& h : holes) hole = hole || (u >= h[0] && u < h[1] && v >= h[2] && v < h[3]);
      if (which < 0 || hole) {
        cloud.x[i] = cloud.y[i] = cloud.z[i] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      const Eigen::Vector3d p = ray * (nearest + gauss(rng) / ray.norm());
      cloud.x[i] = static_cast<float>(p.x());
      cloud.y[i] = static_cast<float>(p.y());
      cloud.z[i] = static_cast<float>(p.z());
      if (shown != nullptr) (*shown)[i] = which;
    }
  }
  return cloud;
}

// Two walls meeting in a vertical concave crease down the middle of the image, 1 m away,
// each turned 30 deg towards the camera.
std::vector<TruePlane> Crease() {
  const Eigen::Vector3d left(std::sin(30 * kDeg), 0.0, -std::cos(30 * kDeg));
  const Eigen::Vector3d right(-std::sin(30 * kDeg), 0.0, -std::cos(30 * kDeg));
  const Eigen::Vector3d corner(0.0, 0.0, 1.0);
  return {{left, -left.dot(corner)}, {right, -right.dot(corner)}};
}

PlaneDetectorConfig Config() {
  PlaneDetectorConfig config = DetectorPreset("paper");
  config.noise.constant_m = 0.001;
  config.noise.linear = 0.0;
  return config;
}

Frame FrameOf(const PlaneDetectorConfig& config, const sensor::OrganizedCloud& cloud) {
  return Frame{config,      cloud,        Eigen::Vector3d::Zero(),
               cloud.width, cloud.height, config.grow_pixels || config.leftover_min_pixels > 0};
}

// The first two stages on a cloud: its cells and the planes they form.
void CellsAndPlanes(const Frame& frame, Cells* cells, Planes* planes) {
  CellFitter(frame.config).Fit(frame, cells);
  RegionGrower().Run(frame, *cells, planes);
}

// The first three stages on a cloud: its cells, their planes, and the pixel assignment's
// labels (into `result`, sized to the frame) and boundary data.
void CellsPlanesAndLabels(const Frame& frame, Cells* cells, Planes* planes, CellLabels* cell_labels,
                          PlaneDetection* result) {
  CellsAndPlanes(frame, cells, planes);
  result->labels.assign(frame.cloud.size(), 0);
  result->width = frame.width, result->height = frame.height;
  PixelAssigner().Run(frame, *cells, *planes, result->labels.data(), cell_labels);
}

TEST(CellFitter, FitsPlanarCellsWithTheirPlanesNormalAndRefusesJumpsAndHoles) {
  const PlaneDetectorConfig config = Config();
  // A wall 1 m away with a second one 0.2 m behind it over the right third: cells across
  // the step hold a depth jump. A hole takes most of one cell.
  const Eigen::Vector3d n(0.0, 0.0, -1.0);
  std::vector<TruePlane> planes = {{n, 1.0}};
  sensor::OrganizedCloud cloud = CloudOf(planes, 0.0005, nullptr, {{{0, 4, 0, 4}}});
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 82; u < kWidth; ++u) {  // 82 is inside the cell of columns 80-84
      const size_t i = static_cast<size_t>(v) * kWidth + u;
      if (cloud.z[i] != cloud.z[i]) continue;
      const float scale = 1.2f;
      cloud.x[i] *= scale, cloud.y[i] *= scale, cloud.z[i] *= scale;
    }
  }
  CellFitter fitter(config);
  Cells cells;
  fitter.Fit(FrameOf(config, cloud), &cells);
  ASSERT_EQ(cells.cells_x, kWidth / 5);
  ASSERT_EQ(cells.cells_y, kHeight / 5);
  EXPECT_EQ(cells.valid_pixels, kWidth * kHeight - 16);
  int planar = 0;
  for (int cy = 0; cy < cells.cells_y; ++cy) {
    for (int cx = 0; cx < cells.cells_x; ++cx) {
      const Cell& cell = cells.cells[cy * cells.cells_x + cx];
      // A cell that cannot be planar is not fitted at all: no moments (the cells are new).
      if (cx == 16) {
        EXPECT_FALSE(cell.planar) << "the cell across the step at " << cx << ", " << cy;
        EXPECT_EQ(cell.moments.count, 0.0) << "a depth jump inside: not fitted";
        EXPECT_EQ(cell.valid, 25);
        continue;
      }
      if (cx == 0 && cy == 0) {
        EXPECT_EQ(cell.valid, 25 - 16);
        EXPECT_FALSE(cell.planar) << "the cell of the hole: 9 of 25 pixels valid";
        EXPECT_EQ(cell.moments.count, 0.0);
        continue;
      }
      ASSERT_TRUE(cell.planar) << cx << ", " << cy;
      ++planar;
      EXPECT_GT(cell.normal.cast<double>().dot(n), std::cos(10 * kDeg)) << cx << ", " << cy;
      EXPECT_NEAR(cell.moments.count, 25.0, 0.0);
    }
  }
  EXPECT_EQ(cells.planar_cells, planar);
}

TEST(RegionGrower, GrowsOneRegionPerWallAndDropsPatchesOfFewCells) {
  const PlaneDetectorConfig config = Config();
  std::vector<TruePlane> planes = Crease();
  // A small plate in front of the left wall (3 x 2 cells: at most max_noise_cells).
  const Eigen::Vector3d plate_n(0.0, 0.0, -1.0);
  sensor::OrganizedCloud cloud = CloudOf(planes, 0.0005);
  const sensor::OrganizedCloud plate = CloudOf({{plate_n, 0.8}}, 0.0005);
  for (int v = 40; v < 50; ++v) {
    for (int u = 20; u < 35; ++u) {
      const size_t i = static_cast<size_t>(v) * kWidth + u;
      cloud.x[i] = plate.x[i], cloud.y[i] = plate.y[i], cloud.z[i] = plate.z[i];
    }
  }
  const Frame frame = FrameOf(config, cloud);
  Cells cells;
  Planes out;
  CellsAndPlanes(frame, &cells, &out);
  ASSERT_EQ(out.regions.size(), 2u);
  EXPECT_EQ(out.from_cells, 2u);
  // Each wall's cells carry one label, the plate's none; labels in order of size.
  const auto label_at = [&](int cx, int cy) { return out.cell_label[cy * cells.cells_x + cx]; };
  const int left = label_at(2, 2), right = label_at(cells.cells_x - 3, 2);
  EXPECT_NE(left, 0);
  EXPECT_NE(right, 0);
  EXPECT_NE(left, right);
  EXPECT_EQ(label_at(5, 8), 0) << "a plate of six cells is noise";
  for (const Region& region : out.regions) {
    EXPECT_GT(region.cells, config.max_noise_cells);
    const Eigen::Vector3d& n = region.normal;
    const double to_left = n.dot(planes[0].normal), to_right = n.dot(planes[1].normal);
    EXPECT_GT(std::max(to_left, to_right), std::cos(1 * kDeg));
  }
  EXPECT_GE(out.regions[0].footprint_pixels, out.regions[1].footprint_pixels);
}

TEST(PixelAssigner, GivesTheCreasesPixelsToTheWallTheyShowAndKeepsEachRowsExtremes) {
  const PlaneDetectorConfig config = Config();
  std::vector<int> shown;
  const sensor::OrganizedCloud cloud = CloudOf(Crease(), 0.0005, &shown);
  const Frame frame = FrameOf(config, cloud);
  Cells cells;
  Planes planes;
  CellsAndPlanes(frame, &cells, &planes);
  ASSERT_EQ(planes.regions.size(), 2u);
  std::vector<uint16_t> labels(cloud.size(), 0);
  PixelAssigner assigner;
  CellLabels out;
  assigner.Run(frame, cells, planes, labels.data(), &out);
  // Which label each wall got, from a pixel far from the crease.
  const int left_label = labels[10 * kWidth + 5], right_label = labels[10 * kWidth + kWidth - 5];
  ASSERT_NE(left_label, 0);
  ASSERT_NE(right_label, 0);
  int wrong = 0, unlabelled = 0;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] == 0) {
      ++unlabelled;
      continue;
    }
    wrong += labels[i] != (shown[i] == 0 ? left_label : right_label);
  }
  // Within 1.5 mm of both walls (3 sigma at 0.5 mm of noise) lies a band about 2 px wide.
  EXPECT_LE(wrong, 2 * kHeight) << "pixels given to the other wall";
  EXPECT_EQ(unlabelled, 0);
  // The crease's cells are boundary cells with both walls as candidates; they met there.
  const int crease_cell = 8 * cells.cells_x + cells.cells_x / 2;
  EXPECT_EQ(out.boundary[crease_cell], 2);
  ASSERT_FALSE(out.near_pairs.empty());
  EXPECT_EQ(out.near_pairs.front(), std::make_pair(0, 1));
  // The rows' extremes, kept while labelling, are those of the labels.
  ASSERT_EQ(out.row_min.size(), 2u * kHeight);
  for (int label = 1; label <= 2; ++label) {
    for (int v = 0; v < kHeight; ++v) {
      int first = std::numeric_limits<int>::max(), last = -1;
      for (int u = 0; u < kWidth; ++u) {
        if (labels[v * kWidth + u] == label) first = std::min(first, u), last = u;
      }
      const size_t slot = static_cast<size_t>(label - 1) * kHeight + v;
      EXPECT_EQ(out.row_min[slot], first) << "label " << label << " row " << v;
      EXPECT_EQ(out.row_max[slot], last) << "label " << label << " row " << v;
    }
  }
  // The boundary pixels' moments are those of the labelled pixels outside interior cells.
  for (int label = 1; label <= 2; ++label) {
    double pixels = 0.0;
    for (size_t c = 0; c < cells.cells.size(); ++c) {
      if (!out.boundary[c]) continue;
      const int cx = static_cast<int>(c) % cells.cells_x, cy = static_cast<int>(c) / cells.cells_x;
      for (int v = cy * 5; v < cy * 5 + 5; ++v) {
        for (int u = cx * 5; u < cx * 5 + 5; ++u) pixels += labels[v * kWidth + u] == label;
      }
    }
    EXPECT_EQ(out.boundary_moments[label - 1].count, pixels) << "label " << label;
  }
}

TEST(PlaneFinisher, RefitsEachWallToItsPixelsAndOrdersThemLargestFirst) {
  const PlaneDetectorConfig config = Config();
  // The crease off centre: the right wall shows more.
  std::vector<TruePlane> planes = Crease();
  const Eigen::Vector3d shift(-0.15, 0.0, 0.0);
  for (TruePlane& p : planes) p.offset -= p.normal.dot(shift);
  const sensor::OrganizedCloud cloud = CloudOf(planes, 0.0005);
  const Frame frame = FrameOf(config, cloud);
  Cells cells;
  Planes found;
  CellLabels cell_labels;
  PlaneDetection result;
  CellsPlanesAndLabels(frame, &cells, &found, &cell_labels, &result);
  PlaneFinisher finisher;
  finisher.Run(frame, cells, cell_labels, &found, &result);
  ASSERT_EQ(result.planes.size(), 2u);
  EXPECT_GT(result.planes[0].pixels, result.planes[1].pixels);
  EXPECT_GT(result.planes[0].plane.normal.dot(planes[1].normal), std::cos(0.5 * kDeg));
  EXPECT_GT(result.planes[1].plane.normal.dot(planes[0].normal), std::cos(0.5 * kDeg));
  int pixels[3] = {0, 0, 0};
  for (uint16_t label : result.labels) ++pixels[label];
  EXPECT_EQ(result.planes[0].pixels, pixels[1]);
  EXPECT_EQ(result.planes[1].pixels, pixels[2]);
  // Each hull lies on its plane.
  for (const DetectedPlane& plane : result.planes) {
    ASSERT_GE(plane.hull_size, 3);
    for (int k = 0; k < plane.hull_size; ++k) {
      const Eigen::Vector3d& p = result.hull_points_m[plane.hull_begin + k];
      EXPECT_NEAR(plane.plane.SignedDistance(p), 0.0, 1e-9);
    }
  }
}

// With fit_interior_pixels, a plane of cells whose pixels are left as lines a pixel high
// (most of them on its own edge: scattered, not a surface) is dropped and its pixels left
// unlabelled; the same plane in bands four pixels high (half its pixels inside) is kept.
TEST(PlaneFinisher, DropsAPlaneOfCellsWhosePixelsAreScatteredLines) {
  PlaneDetectorConfig config = Config();
  config.fit_interior_pixels = true;
  config.grow_pixels = true;  // the finish then sums each plane from the labels
  const std::vector<TruePlane> planes = Crease();
  const sensor::OrganizedCloud cloud = CloudOf(planes, 0.0005);
  const Frame frame = FrameOf(config, cloud);
  const auto finish = [&](int period) {  // drops 1 row of the second plane's in every period
    Cells cells;
    Planes found;
    CellLabels cell_labels;
    PlaneDetection result;
    CellsPlanesAndLabels(frame, &cells, &found, &cell_labels, &result);
    for (int v = 0; v < kHeight; ++v) {
      for (int u = 0; u < kWidth; ++u) {
        uint16_t& label = result.labels[static_cast<size_t>(v) * kWidth + u];
        if (label == 2 && v % period == period - 1) label = 0;  // a dropout line
      }
    }
    PlaneFinisher finisher;
    finisher.Run(frame, cells, cell_labels, &found, &result);
    return result;
  };
  const PlaneDetection lines = finish(2);  // rows one pixel high: none inside
  ASSERT_EQ(lines.planes.size(), 1u);
  for (uint16_t label : lines.labels) EXPECT_LE(label, 1);
  const PlaneDetection bands = finish(5);  // bands of four rows: two of them inside
  ASSERT_EQ(bands.planes.size(), 2u);
  EXPECT_GT(bands.planes[1].pixels, 0);
}

}  // namespace
}  // namespace planegrip::perception::detector
