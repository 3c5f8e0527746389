#include "planegrip/sensor/organized_cloud.hpp"

#include <limits>
#include <string>

#include "planegrip/core/error.hpp"

namespace planegrip::sensor {

void OrganizedCloud::Resize(int new_width, int new_height) {
  width = new_width;
  height = new_height;
  x.resize(size());
  y.resize(size());
  z.resize(size());
}

void BackProject(const DepthImage& depth, const PinholeCamera& camera, double depth_scale_m,
                 OrganizedCloud* cloud) {
  if (depth.width != camera.width_px || depth.height != camera.height_px) {
    throw InputError("depth image is " + std::to_string(depth.width) + " x " +
                     std::to_string(depth.height) + " but the camera model is " +
                     std::to_string(camera.width_px) + " x " + std::to_string(camera.height_px));
  }
  cloud->Resize(depth.width, depth.height);
  cloud->viewpoint_m.setZero();
  const float scale = static_cast<float>(depth_scale_m);
  const float inv_fx = static_cast<float>(1.0 / camera.fx_px);
  const float inv_fy = static_cast<float>(1.0 / camera.fy_px);
  const float cx = static_cast<float>(camera.cx_px), cy = static_cast<float>(camera.cy_px);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  float* __restrict xs = cloud->x.data();
  float* __restrict ys = cloud->y.data();
  float* __restrict zs = cloud->z.data();
  const uint16_t* __restrict d = depth.data.data();
  for (int v = 0; v < depth.height; ++v) {
    const float ry = (static_cast<float>(v) - cy) * inv_fy;
    const size_t row = static_cast<size_t>(v) * depth.width;
    for (int u = 0; u < depth.width; ++u) {
      const size_t i = row + u;
      const float z = d[i] != 0 ? static_cast<float>(d[i]) * scale : nan;
      xs[i] = (static_cast<float>(u) - cx) * inv_fx * z;
      ys[i] = ry * z;
      zs[i] = z;
    }
  }
}

}  // namespace planegrip::sensor
