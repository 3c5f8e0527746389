#include "planegrip/sim/scene.hpp"

#include <algorithm>
#include <functional>
#include <limits>

#include "planegrip/core/error.hpp"
#include "planegrip/core/polygon.hpp"

namespace planegrip::sim {

std::string to_string(ObjectShape shape) {
  switch (shape) {
    case ObjectShape::kBox:
      return "box";
    case ObjectShape::kPrism:
      return "prism";
    case ObjectShape::kPolyhedron:
      return "polyhedron";
  }
  return "unknown";
}

std::vector<Eigen::Vector3d> ObjectVerticesInWorld(const ObjectSpec& object) {
  std::vector<Eigen::Vector3d> p_O;
  switch (object.shape) {
    case ObjectShape::kBox:
      for (double sx : {-0.5, 0.5}) {
        for (double sy : {-0.5, 0.5}) {
          for (double z : {0.0, object.size_m.z()}) {
            p_O.emplace_back(sx * object.size_m.x(), sy * object.size_m.y(), z);
          }
        }
      }
      break;
    case ObjectShape::kPrism:
      for (int i = 0; i < object.sides; ++i) {
        const double angle = 2.0 * M_PI * i / object.sides;
        const Eigen::Vector2d xy =
            object.circumradius_m * Eigen::Vector2d(std::cos(angle), std::sin(angle));
        p_O.emplace_back(xy.x(), xy.y(), 0.0);
        p_O.emplace_back(xy.x(), xy.y(), object.height_m);
      }
      break;
    case ObjectShape::kPolyhedron:
      p_O = object.vertices_m;
      break;
  }
  std::vector<Eigen::Vector3d> p_W;
  for (const Eigen::Vector3d& p : p_O) {
    const Eigen::Vector2d xy = object.X_WO * Eigen::Vector2d(p.x(), p.y());
    p_W.emplace_back(xy.x(), xy.y(), p.z());
  }
  return p_W;
}

std::vector<Eigen::Vector2d> ObjectFootprint(const ObjectSpec& object) {
  std::vector<Eigen::Vector2d> points, hull;
  for (const Eigen::Vector3d& p : ObjectVerticesInWorld(object)) points.emplace_back(p.x(), p.y());
  ConvexHull(&points, &hull, 1e-9);
  return hull;
}

FrontExtent TrueFrontExtent(const ObjectSpec& object, const Pose2& X_WB) {
  const std::vector<Eigen::Vector2d> footprint = ObjectFootprint(object);
  FrontExtent extent;
  double top = 0.0, bottom = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : ObjectVerticesInWorld(object)) {
    top = std::max(top, p.z()), bottom = std::min(bottom, p.z());
  }
  extent.top_z_m = top;
  extent.bottom_z_m = std::isfinite(bottom) ? bottom : 0.0;
  if (footprint.size() < 2) return extent;
  // l and r: the silhouette's extremes across the robot's line of sight (its Y axis), the
  // nearest to the robot of vertices within 5 mm of an extreme; for a box seen square on,
  // the front face's ends. The same definition as perception::EstimateObject's.
  constexpr double kTie = 0.005;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Eigen::Vector2d& p : footprint) {
    const double s = (X_WB.Inverse() * p).y();
    lo = std::min(lo, s), hi = std::max(hi, s);
  }
  double l_near = std::numeric_limits<double>::infinity(), r_near = l_near;
  for (const Eigen::Vector2d& p : footprint) {
    const Eigen::Vector2d p_B = X_WB.Inverse() * p;
    if (p_B.y() >= hi - kTie && p_B.x() < l_near) l_near = p_B.x(), extent.l_W = p;
    if (p_B.y() <= lo + kTie && p_B.x() < r_near) r_near = p_B.x(), extent.r_W = p;
  }
  return extent;
}

std::vector<SceneFace> ObjectFaces(const ObjectSpec& object, const Pose2& X_WB) {
  if (object.shape == ObjectShape::kPolyhedron) {
    throw InputError("named faces are for boxes and prisms, not polyhedra");
  }
  const std::vector<Eigen::Vector2d> footprint = ObjectFootprint(object);
  const double height = object.shape == ObjectShape::kBox ? object.size_m.z() : object.height_m;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& p : footprint) centre += p;
  centre /= static_cast<double>(footprint.size());
  const Eigen::Vector2d towards = (centre - X_WB.position_m).normalized();
  const Eigen::Vector2d robot_left = Rotation2(X_WB.yaw_rad) * Eigen::Vector2d::UnitY();
  std::vector<SceneFace> faces;
  const size_t n = footprint.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = footprint[i], b = footprint[(i + 1) % n];
    const Eigen::Vector2d outward = Eigen::Vector2d((b - a).y(), -(b - a).x()).normalized();
    SceneFace face;
    face.normal_W = Eigen::Vector3d(outward.x(), outward.y(), 0.0);
    face.centre_W = Eigen::Vector3d(0.5 * (a + b).x(), 0.5 * (a + b).y(), 0.5 * height);
    face.outline_W = {
        {a.x(), a.y(), 0.0}, {b.x(), b.y(), 0.0}, {b.x(), b.y(), height}, {a.x(), a.y(), height}};
    face.area_m2 = (b - a).norm() * height;
    faces.push_back(face);
  }
  // Names: the most facing, the most away, the most to the robot's left and right.
  const auto most = [&](const std::function<double(const SceneFace&)>& score) {
    size_t best = 0;
    for (size_t i = 1; i < n; ++i) best = score(faces[i]) > score(faces[best]) ? i : best;
    return best;
  };
  const size_t front = most([&](const SceneFace& f) { return -f.normal_W.head<2>().dot(towards); });
  const size_t back = most([&](const SceneFace& f) { return f.normal_W.head<2>().dot(towards); });
  const size_t left =
      most([&](const SceneFace& f) { return f.normal_W.head<2>().dot(robot_left); });
  const size_t right =
      most([&](const SceneFace& f) { return -f.normal_W.head<2>().dot(robot_left); });
  for (size_t k = 0; k < n; ++k) {
    const size_t i = (front + k) % n;
    faces[i].name = "side" + std::to_string(k);
  }
  faces[front].name = "front";
  if (back != front) faces[back].name = "back";
  if (left != front && left != back) faces[left].name = "left";
  if (right != front && right != back && right != left) faces[right].name = "right";
  SceneFace top;
  top.name = "top";
  top.normal_W = Eigen::Vector3d::UnitZ();
  top.centre_W = Eigen::Vector3d(centre.x(), centre.y(), height);
  for (const auto& p : footprint) top.outline_W.emplace_back(p.x(), p.y(), height);
  top.area_m2 = std::abs(PolygonArea(footprint));
  faces.push_back(top);
  return faces;
}

bool ConvexPolygonsOverlap(const std::vector<Eigen::Vector2d>& a,
                           const std::vector<Eigen::Vector2d>& b) {
  if (a.size() < 3 || b.size() < 3) return false;
  // Separating axis theorem: convex polygons overlap unless some edge normal separates them.
  for (const auto* polygon : {&a, &b}) {
    const std::vector<Eigen::Vector2d>& p = *polygon;
    for (size_t i = 0; i < p.size(); ++i) {
      const Eigen::Vector2d edge = p[(i + 1) % p.size()] - p[i];
      const Eigen::Vector2d axis(-edge.y(), edge.x());
      double a_min = INFINITY, a_max = -INFINITY, b_min = INFINITY, b_max = -INFINITY;
      for (const auto& v : a)
        a_min = std::min(a_min, axis.dot(v)), a_max = std::max(a_max, axis.dot(v));
      for (const auto& v : b)
        b_min = std::min(b_min, axis.dot(v)), b_max = std::max(b_max, axis.dot(v));
      if (a_max <= b_min || b_max <= a_min) return false;
    }
  }
  return true;
}

void CheckSceneAgainstRobot(const Scene& scene, const kinematics::RobotModel& robot,
                            const std::string& scene_file) {
  if (ConvexPolygonsOverlap(ObjectFootprint(scene.object),
                            kinematics::BodyOutline(robot, scene.robot_start))) {
    throw InputError(scene_file +
                     ": the object stands on the robot's start (its footprint overlaps the "
                     "robot's body there): no mission can begin");
  }
}

}  // namespace planegrip::sim
