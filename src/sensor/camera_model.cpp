#include "planegrip/sensor/camera_model.hpp"

#include <cmath>
#include <string>

#include "planegrip/core/error.hpp"

namespace planegrip::sensor {

double HalfHorizontalFov(const PinholeCamera& camera) {
  return std::atan(0.5 * camera.width_px / camera.fx_px);
}

PinholeCamera CameraFromFov(int width_px, int height_px, double horizontal_fov_rad,
                            double vertical_fov_rad) {
  if (width_px <= 0 || height_px <= 0) {
    throw InputError("camera: width_px and height_px must be positive, got " +
                     std::to_string(width_px) + " x " + std::to_string(height_px));
  }
  const auto check_fov = [](double fov, const char* name) {
    if (!(fov > 0.0 && fov < M_PI)) {
      throw InputError(std::string("camera: ") + name + " must be in (0, 180) deg");
    }
  };
  check_fov(horizontal_fov_rad, "horizontal_fov_deg");
  check_fov(vertical_fov_rad, "vertical_fov_deg");
  PinholeCamera camera;
  camera.width_px = width_px;
  camera.height_px = height_px;
  camera.fx_px = 0.5 * width_px / std::tan(0.5 * horizontal_fov_rad);
  camera.fy_px = 0.5 * height_px / std::tan(0.5 * vertical_fov_rad);
  camera.cx_px = 0.5 * (width_px - 1);
  camera.cy_px = 0.5 * (height_px - 1);
  return camera;
}

void ValidateCamera(const PinholeCamera& camera, const char* what) {
  const std::string prefix = std::string(what) + ": ";
  constexpr int kMaxSide = 16384;
  if (camera.width_px < 1 || camera.width_px > kMaxSide || camera.height_px < 1 ||
      camera.height_px > kMaxSide) {
    throw InputError(prefix + "image size " + std::to_string(camera.width_px) + " x " +
                     std::to_string(camera.height_px) + " is not in 1..16384");
  }
  if (!(std::isfinite(camera.fx_px) && camera.fx_px > 0.0 && std::isfinite(camera.fy_px) &&
        camera.fy_px > 0.0)) {
    throw InputError(prefix + "focal lengths fx, fy must be positive and finite");
  }
  if (!(std::isfinite(camera.cx_px) && std::isfinite(camera.cy_px))) {
    throw InputError(prefix + "principal point cx, cy must be finite");
  }
  if (!(camera.cx_px >= 0.0 && camera.cx_px <= camera.width_px && camera.cy_px >= 0.0 &&
        camera.cy_px <= camera.height_px)) {
    throw InputError(prefix + "principal point (" + std::to_string(camera.cx_px) + ", " +
                     std::to_string(camera.cy_px) + ") px is outside the " +
                     std::to_string(camera.width_px) + " x " + std::to_string(camera.height_px) +
                     " image");
  }
}

}  // namespace planegrip::sensor
