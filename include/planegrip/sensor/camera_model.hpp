#pragma once

#include <Eigen/Core>

namespace planegrip::sensor {

/// A pinhole camera in the camera frame C (X right, Y down, Z along the optical axis).
/// Pixel (u, v) with depth z back-projects to ((u - cx) z / fx, (v - cy) z / fy, z).
struct PinholeCamera {
  int width_px = 224;
  int height_px = 171;
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
};

/// A camera from its full horizontal and vertical fields of view (radians) and resolution,
/// principal point at the image centre. The paper's pico flex is 224 x 171 px, 60 x 45 deg.
/// Throws InputError for non-positive sizes or fields of view outside (0, pi).
PinholeCamera CameraFromFov(int width_px, int height_px, double horizontal_fov_rad,
                            double vertical_fov_rad);

/// Half the horizontal field of view about the optical axis, atan(width / (2 fx)) (radians;
/// a principal point at the image centre).
double HalfHorizontalFov(const PinholeCamera& camera);

/// Throws InputError naming `what` (a file or argument) when the camera is unusable: size
/// not in 1..16384, non-finite or non-positive focal lengths, non-finite principal point.
void ValidateCamera(const PinholeCamera& camera, const char* what);

/// Depth noise of a range sensor, as a standard deviation growing with range r (metres):
/// sigma(r) = constant_m + linear * r + quadratic_per_m * r^2.
/// Kinect-type structured light: about 1.4e-3 / m quadratic; time of flight: about 1 % linear.
struct DepthNoiseModel {
  double constant_m = 0.0005;       ///< floor of the noise (quantisation, multipath)
  double linear = 0.0;              ///< fraction of the range (ToF sensors: ~0.01)
  double quadratic_per_m = 0.0015;  ///< structured-light triangulation error, 1/m

  double Sigma(double range_m) const {
    return constant_m + range_m * (linear + quadratic_per_m * range_m);
  }
};

}  // namespace planegrip::sensor

namespace planegrip::sensor {

/// What a depth sensor file (config/sensors/*.yaml) describes.
struct DepthSensorConfig {
  PinholeCamera camera = CameraFromFovDegrees();
  double depth_scale_m = 0.001;  ///< metres per depth unit of the sensor's images
  DepthNoiseModel noise;         ///< its depth noise
  bool has_noise = false;        ///< whether the file gave a noise model

  /// The pico flex of the paper: 224 x 171 px, 60 x 45 deg.
  static PinholeCamera CameraFromFovDegrees() {
    return CameraFromFov(224, 171, 60.0 * M_PI / 180.0, 45.0 * M_PI / 180.0);
  }
};

}  // namespace planegrip::sensor
