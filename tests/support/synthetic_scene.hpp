#pragma once
// Test support: exact depth images of boxes on a floor, ray-cast through a pinhole camera.

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "planegrip/sensor/camera_model.hpp"
#include "planegrip/sensor/organized_cloud.hpp"
#include "planegrip/sim/depth_sensor.hpp"

namespace planegrip::testing {

struct Box {
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();  // centre of the box
  Eigen::Vector3d size = Eigen::Vector3d::Ones();      // along its own x, y, z
  double yaw_rad = 0.0;                                // about world Z
};

struct Scene {
  bool floor = true;  // the plane z = 0 in W
  std::vector<Box> boxes;
  // Camera pose: a camera at `camera_W` looking along `forward_W` with world Z up.
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
};

// A camera at p_WC, looking along +X of W pitched down by pitch_rad (C: X right, Y down,
// Z forward).
inline Eigen::Isometry3d LookingForward(const Eigen::Vector3d& p_WC, double pitch_rad,
                                        double yaw_rad = 0.0) {
  Eigen::Matrix3d R_WC0;                     // camera axes for a level camera looking along +X
  R_WC0.col(0) = -Eigen::Vector3d::UnitY();  // right
  R_WC0.col(1) = -Eigen::Vector3d::UnitZ();  // down
  R_WC0.col(2) = Eigen::Vector3d::UnitX();   // forward
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()).toRotationMatrix() * R_WC0;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = R;
  X_WC.translation() = p_WC;
  return X_WC;
}

// The scene's boxes as convex solids, box b with id 2 + 6 b (so a face f reads 2 + 6 b + f).
inline std::vector<sim::ConvexSolid> Solids(const Scene& scene) {
  std::vector<sim::ConvexSolid> solids;
  for (size_t b = 0; b < scene.boxes.size(); ++b) {
    Eigen::Isometry3d X_WP = Eigen::Isometry3d::Identity();
    X_WP.linear() =
        Eigen::AngleAxisd(scene.boxes[b].yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_WP.translation() = scene.boxes[b].center_W;
    solids.push_back(sim::BoxSolid(X_WP, scene.boxes[b].size, 2 + 6 * static_cast<int>(b)));
  }
  return solids;
}

// Distance along the unit ray to the nearest surface (sim::CastRay), infinity for none;
// `surface` gets 1 for the floor and 2 + 6 * box + face (face: 0 -x, 1 +x, 2 -y, 3 +y, 4 -z,
// 5 +z) for a box face, 0 for none.
inline double CastRay(const Scene& scene, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                      int* surface = nullptr) {
  int solid = 0, face = -1;
  const double t = sim::CastRay(Solids(scene), scene.floor, o, d, &solid, nullptr, &face);
  if (surface != nullptr) *surface = solid > 1 ? solid + face : solid;
  return t;
}

// Which surface each pixel sees (CastRay's numbering), row-major.
inline std::vector<int> RenderSurfaces(const Scene& scene, const sensor::PinholeCamera& camera) {
  std::vector<int> surfaces(static_cast<size_t>(camera.width_px) * camera.height_px, 0);
  for (int v = 0; v < camera.height_px; ++v) {
    for (int u = 0; u < camera.width_px; ++u) {
      const Eigen::Vector3d ray_C((u - camera.cx_px) / camera.fx_px,
                                  (v - camera.cy_px) / camera.fy_px, 1.0);
      CastRay(scene, scene.X_WC.translation(), (scene.X_WC.linear() * ray_C).normalized(),
              &surfaces[static_cast<size_t>(v) * camera.width_px + u]);
    }
  }
  return surfaces;
}

// Depth image in millimetres (planar depth along the optical axis), 0 where nothing is hit
// or beyond max_range_m; Gaussian noise of noise_m (seeded) when positive.
inline sensor::DepthImage RenderDepth(const Scene& scene, const sensor::PinholeCamera& camera,
                                      double noise_m = 0.0, unsigned seed = 1,
                                      double max_range_m = 8.0) {
  sensor::DepthImage image;
  image.width = camera.width_px;
  image.height = camera.height_px;
  image.data.assign(static_cast<size_t>(image.width) * image.height, 0);
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Eigen::Vector3d o = scene.X_WC.translation();
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      const Eigen::Vector3d ray_C((u - camera.cx_px) / camera.fx_px,
                                  (v - camera.cy_px) / camera.fy_px, 1.0);
      const Eigen::Vector3d d = (scene.X_WC.linear() * ray_C).normalized();
      const double t = CastRay(scene, o, d);
      if (!std::isfinite(t) || t > max_range_m) continue;
      double z = t / ray_C.norm();  // planar depth
      if (noise_m > 0.0) z += noise_m * gauss(rng);
      image.data[static_cast<size_t>(v) * image.width + u] =
          static_cast<uint16_t>(std::lround(std::max(0.0, z * 1000.0)));
    }
  }
  return image;
}

// A plane n . p + d = 0 of W, expressed in C (normal pointing towards the camera origin).
inline std::pair<Eigen::Vector3d, double> PlaneInCamera(const Eigen::Isometry3d& X_WC,
                                                        const Eigen::Vector3d& n_W, double d_W) {
  const Eigen::Vector3d n_C = X_WC.linear().transpose() * n_W;
  const double d_C = d_W + n_W.dot(X_WC.translation());
  return d_C >= 0.0 ? std::make_pair(n_C, d_C) : std::make_pair(Eigen::Vector3d(-n_C), -d_C);
}

}  // namespace planegrip::testing
