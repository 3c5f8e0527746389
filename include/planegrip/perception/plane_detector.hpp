#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "planegrip/core/plane.hpp"
#include "planegrip/core/polygon.hpp"
#include "planegrip/sensor/camera_model.hpp"
#include "planegrip/sensor/organized_cloud.hpp"

namespace planegrip::perception {

/// Settings of the cell-based plane detector (paper, Section 3.2, and what makes it hold up on
/// real sensors). The paper's own experiment is cell_size_px = 5,
/// normal_tolerance_rad = 10 deg, max_noise_cells = 10.
struct PlaneDetectorConfig {
  /// Side of the square cells the image is divided into, pixels (paper: 5). 2..64.
  int cell_size_px = 5;
  /// A cell joins a plane only when their normals differ by at most this angle, radians
  /// (paper: 10 deg), widened by three times the cell normal's standard deviation that the
  /// noise model predicts (small cells far away have noisy normals). (0, pi/2).
  double normal_tolerance_rad = 10.0 * M_PI / 180.0;
  /// Planes made of this many cells or fewer are dropped as noise (paper: 10). >= 0.
  int max_noise_cells = 10;
  /// A cell is fitted only when at least this fraction of its pixels is valid. (0, 1].
  double min_valid_fraction = 0.75;
  /// A cell is planar when its RMS residual is at most this many sigma(depth). > 0.
  double planarity_sigmas = 2.5;
  /// A cell whose neighbouring pixels differ in depth by more than this fraction of the depth
  /// holds a depth discontinuity and is not fitted. > 0.
  double depth_jump_ratio = 0.05;
  /// A cell joins a plane only when the RMS distance of its points from the plane is at most
  /// this many sigma(depth); two planes merge only when each centroid lies that close to the
  /// other. > 0.
  double merge_distance_sigmas = 4.0;
  /// Along plane boundaries each pixel is given to the nearest neighbouring plane within
  /// this many sigma(depth). > 0.
  double pixel_distance_sigmas = 3.0;
  /// Assign the pixels of boundary cells one by one (false: region edges follow the cells).
  bool refine_boundaries = true;
  /// After the cells, grow each plane pixel by pixel into the unlabelled pixels next to it
  /// (through bands of non-planar cells along creases, into thin faces' edges): a pixel
  /// joins the plane of a labelled 4-neighbour when it lies within pixel_distance_sigmas of
  /// that plane and no depth jump separates the two. Last, where two planes' pixels meet,
  /// each pixel moves to the nearer plane, so boundaries settle on the creases. Costs a pass
  /// over the image; off for the depth cameras, whose boundary cells already do this.
  bool grow_pixels = false;
  /// Planes the cells cannot see (faces too thin or too small to hold whole planar cells),
  /// found pixel by pixel among the pixels still unlabelled after the cells (and growing):
  /// seeded where a 5 x 5 window is planar within the noise, best first, and grown through
  /// unlabelled pixels within pixel_distance_sigmas of the plane, refitted as it doubles.
  /// One is kept when it reaches this many pixels; 0 turns the search off. >= 0 (and >= 25
  /// when on).
  int leftover_min_pixels = 0;
  /// Fit each plane's final parameters to its pixels off its edge (those whose 4-neighbours
  /// are all in the plane), leaving out the edge pixels, where a range sensor mixes two
  /// surfaces and which growing takes within the noise; a plane with fewer than half its
  /// pixels off its edge is fitted to all of them. Its centroid and RMS are still of all its
  /// pixels. A plane of cells with fewer than a third of its pixels off its edge is dropped:
  /// those are lines scattered between other planes' pixels and dropouts, not a surface
  /// (docs/plane_detection.md, stage 6). Costs a pass over the labels (its effect on ABW's
  /// orientation error and its cost per Kinect frame: docs/BENCHMARK.md).
  bool fit_interior_pixels = false;
  /// Cut a region of cells that fits its points worse than split_rms_sigmas times the noise
  /// in two along a crease, when two planes fit its cells to split_gain of the one's mean
  /// square (docs/plane_detection.md: faces 36 deg apart at 1 % noise, whose small cells'
  /// normals are too noisy for the normal test to keep them apart). (0, 10] and (0, 1).
  /// Flat faces fit at about 0.4 sigma, regions across a decagon's crease at 0.94 to 1.42:
  /// 0.7 lies between (at 1.0 a side merged with its neighbour at 0.96 was kept whole, and
  /// the grip planner took it for a wedge's face: 4 false carries in 100 runs).
  bool split_creases = false;
  double split_rms_sigmas = 0.7;
  double split_gain = 0.7;
  /// The sensor's depth noise, which sets every distance threshold above.
  sensor::DepthNoiseModel noise;
};

/// Throws InputError naming the field when a setting is out of its range.
void ValidateConfig(const PlaneDetectorConfig& config);

/// Outcome of a detection. Defaults to a failure.
enum class DetectionStatus {
  kNoValidPoints,  ///< the cloud held no valid point
  kNoPlanes,       ///< valid points, but no plane survived the noise filter
  kOk,
};
std::string to_string(DetectionStatus status);

/// One detected plane, in the frame of the input cloud.
struct DetectedPlane {
  Plane plane;  ///< unit normal towards the viewpoint, offset in metres
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();
  int pixels = 0;        ///< pixels labelled with this plane
  int cells = 0;         ///< cells that seeded it
  double area_m2 = 0.0;  ///< surface area of its pixels
  double rms_m = 0.0;    ///< RMS point-to-plane residual of its pixels
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();  ///< of (n_x, n_y, n_z, d)
  /// In-plane basis: p = centroid_m + a * axis_u + b * axis_v (axis_u along the larger spread).
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d axis_v = Eigen::Vector3d::UnitY();
  Rectangle2 extent;   ///< minimum-area rectangle, in (a, b) plane coordinates
  int hull_begin = 0;  ///< first vertex in PlaneDetection::hull_points_m
  int hull_size = 0;   ///< number of hull vertices (counter-clockwise about n)
};

/// Result of one frame. Reused across frames without reallocating.
struct PlaneDetection {
  DetectionStatus status = DetectionStatus::kNoValidPoints;
  int width = 0;
  int height = 0;
  /// Largest first, by the pixels of the cells that formed them (before boundary pixels
  /// are assigned one by one, which moves a plane's final count by a few per cent).
  std::vector<DetectedPlane> planes;
  std::vector<Eigen::Vector3d> hull_points_m;  ///< the planes' convex hulls, concatenated
  std::vector<uint16_t> labels;                ///< per pixel: 0 none, k = planes[k - 1]
  int valid_pixels = 0;
  int cells = 0;
  int planar_cells = 0;
};

/// Which sides of the image a plane reaches (within 2 px): where it does, the surface may go
/// on beyond the view.
struct ImageSides {
  bool left = false, right = false;  ///< the image's first and last columns
  bool any() const { return left || right; }
};
/// For `plane`, an index into detection.planes; neither side for an index out of range.
ImageSides PlaneReachesImageSides(const PlaneDetection& detection, int plane);

/// The hull vertices of `plane`, a view into `detection.hull_points_m`.
inline const Eigen::Vector3d* HullBegin(const PlaneDetection& detection,
                                        const DetectedPlane& plane) {
  return detection.hull_points_m.data() + plane.hull_begin;
}

/// Detects planes in organized point clouds. Holds the per-resolution buffers, so a detector
/// used frame after frame at one resolution allocates nothing after the first frame.
///
/// Method: the image is cut into cells; a least-squares plane is fitted to each cell with
/// enough valid pixels and no depth discontinuity, and the cell is planar when its residual
/// is within the sensor's noise at that depth. Planar cells grow into planes, best-fitting
/// seeds first, joining a neighbour when both its normal and its distance agree with the
/// plane; adjacent planes that agree are merged; planes of few cells are dropped; along the
/// planes' boundaries each pixel goes to the nearest plane within the noise; finally each
/// plane is refitted to its pixels. Each of those stages has its own file under
/// src/perception/detector/, and Detect calls them in order.
///
/// Depth, for the noise model, is a point's distance from the viewpoint along Z.
class PlaneDetector {
 public:
  /// Throws InputError when the config is invalid.
  explicit PlaneDetector(const PlaneDetectorConfig& config);
  ~PlaneDetector();
  PlaneDetector(PlaneDetector&&) noexcept;
  PlaneDetector& operator=(PlaneDetector&&) noexcept;

  /// Detects the planes of `cloud` into `result` (its storage is reused). Throws InputError
  /// when the cloud's arrays do not match its size. Invalid (NaN) points are ignored.
  void Detect(const sensor::OrganizedCloud& cloud, PlaneDetection* result);

  const PlaneDetectorConfig& config() const { return config_; }

 private:
  /// The stages and what they hand each other (src/perception/detector/stages.hpp).
  struct Stages;

  PlaneDetectorConfig config_;
  std::unique_ptr<Stages> stages_;
};

}  // namespace planegrip::perception

namespace planegrip::perception {

/// Named starting points for PlaneDetectorConfig:
/// - "paper": the paper's experiment (5-px cells, 10 deg, 10 cells) with a time-of-flight
///   noise model (1 % of depth), for 224 x 171 pico flex frames;
/// - "kinect": 640 x 480 Kinect-type structured-light frames (larger cells, quadratic noise);
/// - "segcomp-abw": the SegComp ABW structured-light scans (512 x 512, about 0.5 mm noise).
/// Throws InputError for an unknown name.
PlaneDetectorConfig DetectorPreset(const std::string& name);

/// The names DetectorPreset accepts.
std::vector<std::string> DetectorPresetNames();

}  // namespace planegrip::perception
