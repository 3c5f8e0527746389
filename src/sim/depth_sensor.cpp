#include "planegrip/sim/depth_sensor.hpp"

#include <cmath>
#include <limits>

#include "planegrip/core/error.hpp"

namespace planegrip::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void AddPlane(ConvexSolid* solid, const Eigen::Vector3d& n, const Eigen::Vector3d& point) {
  const Eigen::Vector3d u = n.normalized();
  solid->planes.emplace_back(u.x(), u.y(), u.z(), -u.dot(point));
}

}  // namespace

ConvexSolid BoxSolid(const Eigen::Isometry3d& X_WP, const Eigen::Vector3d& size, int id) {
  ConvexSolid solid;
  solid.id = id;
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      const Eigen::Vector3d n = sign * X_WP.linear().col(axis);
      AddPlane(&solid, n, X_WP.translation() + 0.5 * size[axis] * n);
    }
  }
  return solid;
}

ConvexSolid ObjectSolid(const ObjectSpec& object, int id) {
  ConvexSolid solid;
  solid.id = id;
  const std::vector<Eigen::Vector3d> points = ObjectVerticesInWorld(object);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  // Every plane through three points with all points on one side is a face (the 3-D hull;
  // objects have few points). Duplicates are dropped.
  const size_t n = points.size();
  double scale = 0.0;
  for (const auto& p : points) scale = std::max(scale, (p - centre).norm());
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      for (size_t k = j + 1; k < n; ++k) {
        Eigen::Vector3d normal = (points[j] - points[i]).cross(points[k] - points[i]);
        if (normal.norm() < 1e-9 * scale * scale) continue;
        normal.normalize();
        if (normal.dot(centre - points[i]) > 0.0) normal = -normal;
        bool face = true;  // until a point lies outside (most triples fail at once)
        for (size_t m = 0; m < n && face; ++m)
          face = normal.dot(points[m] - points[i]) <= 1e-9 * scale;
        if (!face) continue;
        const Eigen::Vector4d plane(normal.x(), normal.y(), normal.z(), -normal.dot(points[i]));
        bool seen = false;
        for (const auto& q : solid.planes) seen = seen || (q - plane).norm() < 1e-9;
        if (!seen) solid.planes.push_back(plane);
      }
    }
  }
  return solid;
}

double CastRay(const std::vector<ConvexSolid>& solids, bool floor, const Eigen::Vector3d& o,
               const Eigen::Vector3d& d, int* surface, Eigen::Vector3d* normal, int* face) {
  double best = kInf;
  int hit = 0, hit_face = -1;
  Eigen::Vector3d hit_normal = Eigen::Vector3d::UnitZ();
  if (floor && d.z() < -1e-12 && o.z() > 0.0) best = -o.z() / d.z(), hit = 1;
  for (const ConvexSolid& solid : solids) {
    double enter = -kInf, exit = kInf;
    Eigen::Vector3d enter_normal = Eigen::Vector3d::Zero();
    int enter_face = -1;
    bool miss = false;
    for (size_t k = 0; k < solid.planes.size(); ++k) {
      const Eigen::Vector4d& plane = solid.planes[k];
      const Eigen::Vector3d n = plane.head<3>();
      const double start = n.dot(o) + plane.w(), rate = n.dot(d);
      if (std::abs(rate) < 1e-15) {
        if (start > 0.0) miss = true;  // parallel and outside
        continue;
      }
      const double t = -start / rate;
      if (rate < 0.0) {
        if (t > enter) enter = t, enter_normal = n, enter_face = static_cast<int>(k);
      } else {
        exit = std::min(exit, t);
      }
    }
    if (miss || enter > exit || enter <= 0.0 || !(enter < best)) continue;
    best = enter, hit = solid.id, hit_normal = enter_normal, hit_face = enter_face;
  }
  if (surface != nullptr) *surface = std::isfinite(best) ? hit : 0;
  if (normal != nullptr) *normal = hit_normal;
  if (face != nullptr) *face = hit > 1 ? hit_face : -1;
  return best;
}

SimulatedDepthSensor::SimulatedDepthSensor(const sensor::PinholeCamera& camera,
                                           const TofNoiseConfig& noise)
    : camera_(camera), noise_(noise) {
  sensor::ValidateCamera(camera_, "simulated depth sensor");
  const auto fail = [](const std::string& field, const std::string& range) {
    throw InputError("simulated depth sensor: " + field + " must be " + range);
  };
  if (!(noise_.constant_sigma_m >= 0.0)) fail("constant_sigma_m", ">= 0");
  if (!(noise_.relative_sigma >= 0.0)) fail("relative_sigma", ">= 0");
  if (!(noise_.min_range_m >= 0.0 && noise_.max_range_m > noise_.min_range_m)) {
    fail("range", "0 <= min_range_m < max_range_m");
  }
  if (!(noise_.grazing_limit_rad > 0.0 && noise_.grazing_limit_rad <= M_PI / 2)) {
    fail("grazing_limit_deg", "in (0, 90]");
  }
  if (!(noise_.edge_jump_m > 0.0)) fail("edge_jump_m", "> 0");
  if (!(noise_.flying_pixel_probability >= 0.0 && noise_.flying_pixel_probability <= 1.0)) {
    fail("flying_pixel_probability", "in [0, 1]");
  }
}

sensor::DepthImage SimulatedDepthSensor::Render(const std::vector<ConvexSolid>& solids,
                                                const Eigen::Isometry3d& X_WC, std::mt19937* rng,
                                                std::vector<int>* surfaces) const {
  const int w = camera_.width_px, h = camera_.height_px;
  const size_t n = static_cast<size_t>(w) * h;
  std::vector<double> depth(n, 0.0);  // planar depth, 0 = none
  if (surfaces != nullptr) surfaces->assign(n, 0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Eigen::Vector3d o = X_WC.translation();
  const double cos_grazing = std::cos(noise_.grazing_limit_rad);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const size_t i = static_cast<size_t>(v) * w + u;
      const Eigen::Vector3d ray_C((u - camera_.cx_px) / camera_.fx_px,
                                  (v - camera_.cy_px) / camera_.fy_px, 1.0);
      const Eigen::Vector3d d = (X_WC.linear() * ray_C).normalized();
      int surface = 0;
      Eigen::Vector3d normal;
      const double t = CastRay(solids, true, o, d, &surface, &normal);
      if (!std::isfinite(t) || t < noise_.min_range_m || t > noise_.max_range_m) continue;
      if (noise_.enabled && std::abs(normal.dot(d)) < cos_grazing) continue;  // grazing
      double distance = t;
      if (noise_.enabled) {
        distance += (noise_.constant_sigma_m + noise_.relative_sigma * t) * gauss(*rng);
      }
      depth[i] = std::max(0.0, distance / ray_C.norm());
      if (surfaces != nullptr) (*surfaces)[i] = surface;
    }
  }
  if (noise_.enabled && noise_.flying_pixel_probability > 0.0) {
    // Flying pixels: at a depth edge a pixel sees both surfaces and returns a mixture.
    const std::vector<double> clean = depth;
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const size_t i = static_cast<size_t>(v) * w + u;
        if (clean[i] <= 0.0) continue;
        double other = 0.0;
        const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
        for (int k = 0; k < 4; ++k) {
          const int nu = u + du[k], nv = v + dv[k];
          if (nu < 0 || nv < 0 || nu >= w || nv >= h) continue;
          const double z = clean[static_cast<size_t>(nv) * w + nu];
          if (z > 0.0 && std::abs(z - clean[i]) > noise_.edge_jump_m &&
              std::abs(z - clean[i]) > std::abs(other - clean[i])) {
            other = z;
          }
        }
        if (other > 0.0 && uniform(*rng) < noise_.flying_pixel_probability) {
          const double mix = uniform(*rng);
          depth[i] = (1.0 - mix) * clean[i] + mix * other;
        }
      }
    }
  }
  sensor::DepthImage image;
  image.width = w;
  image.height = h;
  image.data.resize(n);
  for (size_t i = 0; i < n; ++i) {
    image.data[i] = static_cast<uint16_t>(std::min(65535.0, std::round(depth[i] * 1000.0)));
  }
  return image;
}

}  // namespace planegrip::sim
