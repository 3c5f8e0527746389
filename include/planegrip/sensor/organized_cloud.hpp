#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "planegrip/sensor/camera_model.hpp"

namespace planegrip::sensor {

/// A 16-bit depth image, row-major, 0 = no measurement. Depth in metres is value * scale.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<uint16_t> data;
};

/// An organized point cloud: one point per pixel of a width x height grid, row-major, stored
/// as separate coordinate arrays (metres). An invalid pixel has x = y = z = NaN.
/// The grid need not come from a pinhole camera (SegComp ABW scans do not); neighbours in the
/// grid are neighbours on the surface, and `viewpoint_m` is where the sensor was.
struct OrganizedCloud {
  int width = 0;
  int height = 0;
  std::vector<float> x, y, z;
  Eigen::Vector3f viewpoint_m = Eigen::Vector3f::Zero();

  /// Sets the size; keeps the storage when it is already large enough (no reallocation).
  void Resize(int new_width, int new_height);
  size_t size() const { return static_cast<size_t>(width) * static_cast<size_t>(height); }
  bool IsValid(size_t i) const { return z[i] == z[i]; }  // NaN compares unequal
  Eigen::Vector3f Point(size_t i) const { return {x[i], y[i], z[i]}; }
};

/// Back-projects a depth image through a pinhole camera into `cloud` (camera frame, metres),
/// reusing its storage. Zero depth becomes an invalid (NaN) point.
/// Throws InputError when the image size differs from the camera's.
void BackProject(const DepthImage& depth, const PinholeCamera& camera, double depth_scale_m,
                 OrganizedCloud* cloud);

}  // namespace planegrip::sensor
