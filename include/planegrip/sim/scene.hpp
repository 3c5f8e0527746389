#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "planegrip/core/pose.hpp"
#include "planegrip/kinematics/robot_model.hpp"

namespace planegrip::sim {

enum class ObjectShape { kBox, kPrism, kPolyhedron };
std::string to_string(ObjectShape shape);

/// The object of a scene (docs/scenes.md). Every shape is a convex solid standing on the
/// floor; its frame O has its origin on the floor under the object's centre, Z up.
struct ObjectSpec {
  ObjectShape shape = ObjectShape::kBox;
  /// Box: length (x), width (y), height (z), metres.
  Eigen::Vector3d size_m{0.205, 0.270, 0.150};
  /// Prism: a regular, upright prism of `sides` sides.
  int sides = 6;
  double circumradius_m = 0.13;
  double height_m = 0.15;
  /// Polyhedron: the convex hull of these points of O (z >= 0), metres.
  std::vector<Eigen::Vector3d> vertices_m;
  /// Where it stands: X_WO, the object's centre on the floor and its yaw.
  Pose2 X_WO{{0.5725, 0.0}, 0.0};
  double mass_kg = 0.4;
  double friction = 0.6;
};

/// A scene: the object and where the robot starts. Loaded by io::LoadScene.
struct Scene {
  std::string name;
  ObjectSpec object;
  Pose2 robot_start;  ///< X_WB at the start; W's origin is usually this pose
  unsigned seed = 1;
};

/// The object's vertices in W (box: 8, prism: 2 x sides, polyhedron: its points).
std::vector<Eigen::Vector3d> ObjectVerticesInWorld(const ObjectSpec& object);

/// The object's footprint in W: the convex hull of its vertices on the floor,
/// counter-clockwise.
std::vector<Eigen::Vector2d> ObjectFootprint(const ObjectSpec& object);

/// Whether two convex polygons (counter-clockwise or clockwise, in order) overlap: no
/// separating axis among their edges' normals. Touching edges do not overlap.
bool ConvexPolygonsOverlap(const std::vector<Eigen::Vector2d>& a,
                           const std::vector<Eigen::Vector2d>& b);

/// Throws InputError naming `scene_file` when the object stands on the robot's start (its
/// footprint overlaps the body's outline there), a scene no mission can begin in.
void CheckSceneAgainstRobot(const Scene& scene, const kinematics::RobotModel& robot,
                            const std::string& scene_file);

/// The extent a robot at `X_WB` sees in front of it (the paper's Section 4.1, Fig. 3): l and
/// r the object's extremes across the robot's line of sight (the nearest of vertices within
/// 5 mm of an extreme: for a box seen square on, its front face's ends), and the top and
/// bottom heights. What perception::EstimateObject measures, with perfect data.
struct FrontExtent {
  Eigen::Vector2d l_W = Eigen::Vector2d::Zero();
  Eigen::Vector2d r_W = Eigen::Vector2d::Zero();
  double top_z_m = 0.0;
  double bottom_z_m = 0.0;
};
FrontExtent TrueFrontExtent(const ObjectSpec& object, const Pose2& X_WB);

/// A flat face of the object, in W, with its outward normal.
struct SceneFace {
  std::string name;
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitX();
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> outline_W;  ///< corners, in order
  double area_m2 = 0.0;
};

/// The side faces and the top of a box or prism, named as a robot at X_WB sees them: "front"
/// (facing it), "back", "left" (towards its +Y), "right", "top"; a prism's other sides are
/// "side1".. counter-clockwise from the front. Throws InputError for a polyhedron.
std::vector<SceneFace> ObjectFaces(const ObjectSpec& object, const Pose2& X_WB);

}  // namespace planegrip::sim
