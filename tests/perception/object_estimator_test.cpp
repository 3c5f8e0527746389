#include "planegrip/perception/object_estimator.hpp"

#include <gtest/gtest.h>

#include "planegrip/core/polygon.hpp"
#include "planegrip/io/robot_loader.hpp"
#include "planegrip/sim/depth_sensor.hpp"
#include "planegrip/sim/scene.hpp"

namespace planegrip::perception {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The planes the robot at X_WB sees of `object`, through the URDF's camera and the
// simulated sensor (faults off, or the default time-of-flight faults).
std::vector<WorldPlane> View(const sim::ObjectSpec& object, const Pose2& X_WB, bool faults,
                             unsigned seed = 1, bool measure_ends = false) {
  const kinematics::RobotModel robot = io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                                                          "/config/robot/planegrip_quadruped.urdf");
  const Eigen::Isometry3d X_WC = kinematics::CameraPoseInWorld(robot, X_WB);
  sim::TofNoiseConfig noise;
  noise.enabled = faults;
  const sensor::PinholeCamera camera = sensor::CameraFromFov(224, 171, 60 * kDeg, 45 * kDeg);
  std::mt19937 rng(seed);
  const sensor::DepthImage depth =
      sim::SimulatedDepthSensor(camera, noise).Render({sim::ObjectSolid(object)}, X_WC, &rng);
  sensor::OrganizedCloud cloud;
  sensor::BackProject(depth, camera, 0.001, &cloud);
  PlaneDetection detection;
  PlaneDetector(DetectorPreset("paper")).Detect(cloud, &detection);
  std::vector<WorldPlane> planes = PlanesInWorld(detection, X_WC);
  if (measure_ends) MeasureFaceEnds(detection, cloud, X_WC, DetectorPreset("paper"), 0.03, &planes);
  return planes;
}

// The front face (normal -X) of `planes`.
const WorldPlane* Front(const std::vector<WorldPlane>& planes) {
  const WorldPlane* front = nullptr;
  for (const WorldPlane& p : planes) {
    if (p.plane.normal.x() < -0.95 && (front == nullptr || p.area_m2 > front->area_m2)) front = &p;
  }
  return front;
}

TEST(MeasureFaceEnds, AnObliqueFrontEndsAtItsCornersNotAlongTheFloorCrease) {
  // From the left view Q of the paper (157.9, 447.4) mm at -45.1 deg: the front face's far end
  // is its corner with the right face, at y = -0.135; floor pixels along the crease join the
  // face's outline past it. Its near end is the corner with the left face, y = 0.135.
  double outline_error = 0.0, ends_error = 0.0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const std::vector<WorldPlane> planes =
        View(sim::ObjectSpec{}, Pose2{{0.1579, 0.4474}, -45.1 * kDeg}, true, seed, true);
    const WorldPlane* front = Front(planes);
    ASSERT_NE(front, nullptr) << seed;
    ASSERT_TRUE(front->has_ends) << seed;
    const Eigen::Vector2d along = AlongFace(front->plane.normal);  // -Y for a normal -X
    const Eigen::Vector2d ends = EndsAlong(*front, along), outline = ExtentAlong(*front, along);
    // Along -Y: the corner at y = 0.135 is at -0.135, the one at y = -0.135 at +0.135.
    EXPECT_NEAR(ends.x(), -0.135, 0.006) << seed;
    EXPECT_NEAR(ends.y(), 0.135, 0.006) << seed;
    ends_error += std::abs(ends.x() + 0.135) + std::abs(ends.y() - 0.135);
    outline_error += std::abs(outline.x() + 0.135) + std::abs(outline.y() - 0.135);
    EXPECT_GT(front->end_lo_W.z(), 0.03) << seed;  // above the crease
  }
  EXPECT_LT(ends_error, 0.5 * outline_error);
}

// The paper box seen square on from O without the sensor's faults, its planes detected,
// and the front's labelled pixels' bounds in the image.
struct FrontFromO {
  FrontFromO() {
    const kinematics::RobotModel robot = io::LoadRobotModel(
        std::string(PLANEGRIP_SOURCE_DIR) + "/config/robot/planegrip_quadruped.urdf");
    X_WC = kinematics::CameraPoseInWorld(robot, Pose2{});
    std::mt19937 rng(4);
    const sensor::DepthImage depth = sim::SimulatedDepthSensor(camera, sim::TofNoiseConfig{})
                                         .Render({sim::ObjectSolid(sim::ObjectSpec{})}, X_WC, &rng);
    sensor::BackProject(depth, camera, 0.001, &cloud);
    PlaneDetector(config).Detect(cloud, &detection);
    const std::vector<WorldPlane> planes = PlanesInWorld(detection, X_WC);
    const WorldPlane* front = Front(planes);
    if (front == nullptr) return;
    index = static_cast<int>(front - planes.data());
    const uint16_t label = static_cast<uint16_t>(index + 1);
    for (int v = 0; v < camera.height_px; ++v) {
      for (int u = 0; u < camera.width_px; ++u) {
        if (detection.labels[v * camera.width_px + u] != label) continue;
        first = std::min(first, u), last = std::max(last, u);
        top = std::min(top, v), bottom = std::max(bottom, v);
      }
    }
  }
  // Relabels the front's pixels in columns [u0, last] and rows [top, v1) as `label`.
  void Relabel(int u0, int v1, uint16_t label) {
    for (int v = top; v < v1; ++v) {
      for (int u = u0; u <= last; ++u) {
        uint16_t& l = detection.labels[v * camera.width_px + u];
        if (l == index + 1) l = label;
      }
    }
  }
  // The front's measured ends along AlongFace (-Y), after MeasureFaceEnds.
  Eigen::Vector2d Ends() const {
    std::vector<WorldPlane> planes = PlanesInWorld(detection, X_WC);
    MeasureFaceEnds(detection, cloud, X_WC, config, 0.03, &planes);
    const WorldPlane& front = planes[index];
    EXPECT_TRUE(front.has_ends);
    return EndsAlong(front, AlongFace(front.plane.normal));
  }

  const sensor::PinholeCamera camera = sensor::CameraFromFov(224, 171, 60 * kDeg, 45 * kDeg);
  const PlaneDetectorConfig config = DetectorPreset("paper");
  Eigen::Isometry3d X_WC;
  sensor::OrganizedCloud cloud;
  PlaneDetection detection;
  int index = -1;
  int first = 1 << 20, last = -1, top = 1 << 20, bottom = -1;
};

TEST(MeasureFaceEnds, AFacePartlyLeftUnlabelledEndsWhereItsDepthDoes) {
  // The detector leaves parts of a face unlabelled (the offset box seen from O: a third of
  // its front). Here the front's labels are taken off its right third in the upper rows: the
  // face still ends where its depth leaves the plane, at y = -0.135.
  FrontFromO view;
  ASSERT_GE(view.index, 0);
  view.Relabel(view.last - (view.last - view.first) / 3,
               view.top + 8 * (view.bottom - view.top) / 10, 0);
  const Eigen::Vector2d ends = view.Ends();  // along -Y
  EXPECT_NEAR(ends.x(), -0.135, 0.005);
  EXPECT_NEAR(ends.y(), 0.135, 0.005);
}

TEST(MeasureFaceEnds, AFaceSplitIntoPiecesEndsWhereItsLastPieceDoes) {
  // The detector splits a noisy face into pieces a few degrees apart (the wide box seen from
  // G, seed 2445673268: its front's right end a plane of its own, 7.7 deg off, and the front
  // 28 mm short). Here the front's right third, every row, is given to a plane of its own:
  // 7 deg off it is a piece, and the front still ends at its corner, y = -0.135; 15 deg off
  // it is another face, and the front ends where that begins, about 90 mm short.
  for (const double off_deg : {7.0, 15.0}) {
    FrontFromO view;
    ASSERT_GE(view.index, 0);
    DetectedPlane piece = view.detection.planes[view.index];
    piece.plane.normal = Eigen::AngleAxisd(off_deg * kDeg, Eigen::Vector3d::UnitY()) *
                         piece.plane.normal;  // about the camera's vertical: still upright
    piece.hull_size = 0;
    view.detection.planes.push_back(piece);
    view.Relabel(view.last - (view.last - view.first) / 3, view.bottom + 1,
                 static_cast<uint16_t>(view.detection.planes.size()));
    const Eigen::Vector2d ends = view.Ends();
    EXPECT_NEAR(ends.x(), -0.135, 0.005) << off_deg;
    if (off_deg < 10.0) {
      EXPECT_NEAR(ends.y(), 0.135, 0.005) << off_deg;
    } else {
      EXPECT_NEAR(ends.y(), 0.135 - 0.09, 0.01) << off_deg;
    }
  }
}

TEST(MeasureFaceEnds, ThePaperBoxWidthFromO) {
  // Square on, with the sensor's faults: the front's measured ends give the width within a
  // pixel or two (1.6 mm each at 0.3 m), not biased by the mixed pixels at its sides.
  double sum = 0.0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const ObjectEstimate dut =
        EstimateObject(View(sim::ObjectSpec{}, Pose2{}, true, seed, true), Pose2{}, {});
    ASSERT_EQ(dut.status, ObjectStatus::kOk) << seed;
    EXPECT_NEAR(dut.width_m, 0.270, 0.005) << seed;
    sum += dut.width_m - 0.270;
  }
  EXPECT_NEAR(sum / 10, 0.0, 0.002);
}

TEST(EstimateObject, ThePaperBoxFromO) {
  const ObjectEstimate dut = EstimateObject(View(sim::ObjectSpec{}, Pose2{}, false), Pose2{}, {});
  ASSERT_EQ(dut.status, ObjectStatus::kOk);
  EXPECT_NEAR(dut.width_m, 0.270, 0.010);
  EXPECT_NEAR(dut.height_m, 0.150, 0.005);
  EXPECT_NEAR(dut.l_W.x(), 0.470, 0.005);
  EXPECT_NEAR(dut.l_W.y(), 0.135, 0.010);  // l on the left (+Y)
  EXPECT_NEAR(dut.r_W.y(), -0.135, 0.010);
  EXPECT_NEAR(dut.bottom_z_m, 0.0, 0.003);
  EXPECT_GE(dut.faces.size(), 1u);
}

TEST(EstimateObject, WithTimeOfFlightNoiseTheWidthAndHeightHold) {
  // The paper measured 260.1 x 148.0 mm of its 270 x 150 mm box.
  for (unsigned seed : {1u, 2u, 3u}) {
    const ObjectEstimate dut =
        EstimateObject(View(sim::ObjectSpec{}, Pose2{}, true, seed), Pose2{}, {});
    ASSERT_EQ(dut.status, ObjectStatus::kOk) << seed;
    EXPECT_NEAR(dut.width_m, 0.270, 0.020) << seed;
    EXPECT_NEAR(dut.height_m, 0.150, 0.010) << seed;
  }
}

TEST(EstimateObject, ARotatedBoxOffTheCentreLine) {
  sim::ObjectSpec box;
  box.X_WO = Pose2{{0.60, 0.10}, 20 * kDeg};
  const ObjectEstimate dut = EstimateObject(View(box, Pose2{}, false), Pose2{}, {});
  ASSERT_EQ(dut.status, ObjectStatus::kOk);
  // The front face is the 270 mm one, turned by 20 deg.
  EXPECT_NEAR(dut.width_m, 0.270, 0.015);
  const Eigen::Vector2d edge = dut.l_W - dut.r_W;
  EXPECT_NEAR(std::atan2(edge.y(), edge.x()), 90 * kDeg + 20 * kDeg, 3 * kDeg);
}

TEST(EstimateObject, StatusesWithoutFloorOrObject) {
  EXPECT_EQ(EstimateObject({}, Pose2{}, {}).status, ObjectStatus::kNoFloor);
  // Only the floor: a box far out of range leaves nothing standing on it.
  sim::ObjectSpec far;
  far.X_WO.position_m = {8.0, 0.0};
  const ObjectEstimate dut = EstimateObject(View(far, Pose2{}, false), Pose2{}, {});
  EXPECT_EQ(dut.status, ObjectStatus::kNoObject);
  EXPECT_GE(dut.floor, 0);
}

// The planes of O, P and Q (as the paper's views stand: ahead, and 45 deg to each side at
// the same range), unfused, and the sensors' positions.
struct ThreeViews {
  std::vector<WorldPlane> planes;
  std::vector<Eigen::Vector2d> sensors_W;
};
ThreeViews ViewsAround(const sim::ObjectSpec& object, unsigned seed) {
  const kinematics::RobotModel robot = io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                                                          "/config/robot/planegrip_quadruped.urdf");
  ThreeViews views;
  const Eigen::Vector2d c = object.X_WO.position_m;
  for (double bearing : {180.0, -135.0, 135.0}) {
    const Eigen::Vector2d u(std::cos(bearing * kDeg), std::sin(bearing * kDeg));
    const Pose2 X_WB{c + 0.60 * u, std::atan2(-u.y(), -u.x())};
    const std::vector<WorldPlane> seen = View(object, X_WB, true, seed++, true);
    views.planes.insert(views.planes.end(), seen.begin(), seen.end());
    views.sensors_W.push_back(kinematics::CameraPoseInWorld(robot, X_WB).translation().head<2>());
  }
  return views;
}

TEST(BoundFootprint, HoldsTheWholeObjectAndClosesBehindIt) {
  // A box, and prisms whose backs no view sees, a few degrees off the robot's axis.
  std::vector<sim::ObjectSpec> objects(4);
  objects[0].X_WO = {{0.60, 0.0}, 5 * kDeg};
  for (int k = 1; k < 4; ++k) {
    objects[k].shape = sim::ObjectShape::kPrism;
    objects[k].sides = 4 + 2 * k - 1;  // 5, 7, 9
    objects[k].X_WO = {{0.60, 0.03 * k}, 7.0 * k * kDeg};
  }
  for (size_t k = 0; k < objects.size(); ++k) {
    const ThreeViews views = ViewsAround(objects[k], static_cast<unsigned>(10 * k + 1));
    const ObjectEstimate estimate = EstimateObject(views.planes, Pose2{}, {});
    ASSERT_EQ(estimate.status, ObjectStatus::kOk) << k;
    const FootprintBound dut = BoundFootprint(views.planes, estimate, views.sensors_W, {});
    EXPECT_TRUE(dut.closed) << k;
    const std::vector<Eigen::Vector2d> truth = sim::ObjectFootprint(objects[k]);
    // Within 3 mm: a face cut from its neighbour at a crease is fitted to fewer pixels (the
    // 7-sided prism's corner lies 2.4 mm outside since the paper preset splits creases).
    for (const auto& corner : truth) {
      EXPECT_LT(DistanceToPolygon(dut.bound_W, corner), 3e-3) << k << ": " << corner.transpose();
    }
    for (const auto& p : dut.seen_W) EXPECT_LT(DistanceToPolygon(dut.bound_W, p), 1e-9) << k;
    // Bounded near the object, not by the square (whose area is 1.44 m^2).
    EXPECT_LT(PolygonArea(dut.bound_W), 2.5 * PolygonArea(truth)) << k;
    EXPECT_NEAR(dut.unseen_area_m2, PolygonArea(dut.bound_W) - PolygonArea(dut.seen_W), 1e-9);
  }
}

TEST(BoundFootprint, AFaceSeenFromOneViewLeavesTheBoundOpenBehindIt) {
  // One face, x = 0.5, seen from the origin: the object is behind it, inside the sensor's
  // silhouette lines, and the rest is the square's (not closed).
  WorldPlane face;
  face.plane.normal = -Eigen::Vector3d::UnitX();
  face.plane.offset_m = 0.5;
  face.centroid_W = {0.5, 0.0, 0.075};
  face.hull_W = {{0.5, -0.1, 0}, {0.5, 0.1, 0}, {0.5, 0.1, 0.15}, {0.5, -0.1, 0.15}};
  ObjectEstimate estimate;
  estimate.faces = {0};
  estimate.footprint_W = {{0.5, -0.1}, {0.5, 0.1}};
  const FootprintBound dut = BoundFootprint({face}, estimate, {Eigen::Vector2d::Zero()}, {});
  EXPECT_FALSE(dut.closed);
  ASSERT_GE(dut.bound_W.size(), 3u);
  for (const auto& p : dut.bound_W) {
    EXPECT_GE(p.x(), 0.5 - 0.01 - 1e-9);  // behind the face (less its margin)
    EXPECT_LE(std::abs(p.y()), 0.1 / 0.5 * p.x() + 0.02 * 1.02 + 1e-9);  // inside the lines
  }
  // The face's margin is on the side towards the sensor: a point 0.9 margins in front of the
  // face is inside the bound, one 1.1 margins in front is not.
  const double margin = FootprintBoundConfig{}.face_margin_m;
  EXPECT_LT(DistanceToPolygon(dut.bound_W, {0.5 - 0.9 * margin, 0.0}), 1e-9);
  EXPECT_GT(DistanceToPolygon(dut.bound_W, {0.5 - 1.1 * margin, 0.0}), 0.05 * margin);
}

}  // namespace
}  // namespace planegrip::perception
