#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "planegrip/core/pose.hpp"
#include "planegrip/kinematics/robot_model.hpp"
#include "planegrip/planning/grip_planner.hpp"
#include "planegrip/planning/observation_planner.hpp"

namespace planegrip::io {

/// A piece of text as drawn on a figure: its ink box in pixels (x right, y down).
struct TextBox {
  std::string text;
  double x_min_px = 0.0, y_min_px = 0.0, x_max_px = 0.0, y_max_px = 0.0;
};

/// What a figure drew, for checking it: the canvas and every line of text. All text is kept
/// inside the canvas: text too wide for it is shrunk (to 10 of 14 px at most), then wrapped at
/// spaces, then moved in from the edges.
struct FigureLayout {
  int width_px = 0, height_px = 0;
  std::vector<TextBox> text;
};

/// Top view in the manner of the paper's Fig. 5: the object's footprint, the robot at the
/// start and at P and Q with the sensor's view cones. Writes `prefix`.png and `prefix`.svg
/// (the same drawing). Throws InputError naming the file when it cannot be written.
FigureLayout DrawObservationFigure(const std::string& prefix, const planning::ObservationPlan& plan,
                                   const std::vector<Eigen::Vector2d>& footprint_W,
                                   const Pose2& start, const kinematics::RobotModel& robot,
                                   const planning::ObservationPlannerConfig& config);

/// Top view in the manner of Figs. 9 and 10: the footprint, the gripped faces' centres and
/// the line f, each gripped face's friction cone, every candidate pose (feasible green,
/// rejected grey), the chosen pose with the body and both arms' postures, and the robot
/// where it was. `prefix`.png and .svg.
FigureLayout DrawGripFigure(const std::string& prefix, const planning::GripPlan& plan,
                            const std::vector<planning::GripFace>& faces,
                            const std::vector<Eigen::Vector2d>& footprint_W, const Pose2& current,
                            const kinematics::RobotModel& robot);

/// What a mission's top view shows (the paper's Figs. 11 and 12): the true object, the fused
/// planes' outlines on the floor, the robot at each pose as believed (outline) and as it
/// truly was (filled), and the path of the object's centre while it was carried.
struct MissionFigure {
  std::vector<Eigen::Vector2d> true_footprint_W;
  std::vector<std::vector<Eigen::Vector2d>> fused_outlines_W;
  std::vector<Eigen::Vector2d> footprint_bound_W;  ///< drawn dashed (may be empty)
  struct Pose {
    std::string name;
    Pose2 believed, truth;
  };
  std::vector<Pose> poses;
  std::vector<Eigen::Vector2d> object_path_W;
};
FigureLayout DrawMissionFigure(const std::string& prefix, const MissionFigure& figure,
                               const kinematics::RobotModel& robot);

/// A bar chart of means with +-1 standard deviation whiskers, one bar per entry, for the
/// trials' figures (the paper's Figs. 13 and 14). `prefix`.png and .svg.
struct Bar {
  std::string label;
  double mean = 0.0, std = 0.0;
  int count = 0;  ///< 0: no data, drawn as "n/a"
};
FigureLayout DrawBarChart(const std::string& prefix, const std::string& title,
                          const std::string& unit, const std::vector<Bar>& bars);

/// The figures' mapping from W to pixels, for checking what is drawn where: the given
/// points fit with a margin, and +X points up and +Y left, as in the paper's top views.
struct FigureFrame {
  double scale_px_per_m = 1.0;
  Eigen::Vector2d centre_W = Eigen::Vector2d::Zero();
  int width_px = 800, height_px = 800;
  Eigen::Vector2d ToPixel(const Eigen::Vector2d& p_W) const;
};
FigureFrame FitFigure(const std::vector<Eigen::Vector2d>& points_W, int width_px = 800,
                      int height_px = 800);

}  // namespace planegrip::io
