#include "planegrip/io/figures.hpp"
#include "planegrip/io/scene_loader.hpp"

#include <cairo.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "planegrip/core/error.hpp"
#include "planegrip/io/robot_loader.hpp"
#include "planegrip/sim/scene.hpp"
#include "support/temp_dir.hpp"

namespace planegrip::io {
namespace {

// The colour at a pixel of a PNG, as 0..255 (r, g, b).
Eigen::Vector3i PixelAt(const std::string& png, const Eigen::Vector2d& p) {
  cairo_surface_t* image = cairo_image_surface_create_from_png(png.c_str());
  EXPECT_EQ(cairo_surface_status(image), CAIRO_STATUS_SUCCESS);
  const unsigned char* data = cairo_image_surface_get_data(image);
  const int stride = cairo_image_surface_get_stride(image);
  const int x = static_cast<int>(p.x()), y = static_cast<int>(p.y());
  const uint32_t argb = *reinterpret_cast<const uint32_t*>(data + y * stride + 4 * x);
  cairo_surface_destroy(image);
  return {static_cast<int>((argb >> 16) & 0xff), static_cast<int>((argb >> 8) & 0xff),
          static_cast<int>(argb & 0xff)};
}

// Every line of text a figure drew lies inside its canvas, and there is some.
void ExpectTextInside(const FigureLayout& layout) {
  EXPECT_FALSE(layout.text.empty());
  for (const TextBox& box : layout.text) {
    EXPECT_GE(box.x_min_px, 0.0) << box.text;
    EXPECT_GE(box.y_min_px, 0.0) << box.text;
    EXPECT_LE(box.x_max_px, layout.width_px) << box.text;
    EXPECT_LE(box.y_max_px, layout.height_px) << box.text;
    EXPECT_GT(box.x_max_px, box.x_min_px) << box.text;
  }
}

// The text of a figure joined, in the order drawn.
std::string AllText(const FigureLayout& layout) {
  std::string all;
  for (const TextBox& box : layout.text) all += box.text + "\n";
  return all;
}

TEST(DrawObservationFigure, DrawsTheObjectAndTheRobotWhereTheyAre) {
  testing::TempDir dir;
  const kinematics::RobotModel robot =
      LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) + "/config/robot/planegrip_quadruped.urdf");
  const sim::ObjectSpec box;
  const sim::FrontExtent front = sim::TrueFrontExtent(box, Pose2{});
  const planning::ObservationPlannerConfig config;
  const planning::ObservationPlan plan =
      planning::PlanObservations({front.l_W, front.r_W, front.top_z_m, front.bottom_z_m}, config);
  const FigureLayout layout = DrawObservationFigure(
      dir.File("fig5"), plan, sim::ObjectFootprint(box), Pose2{}, robot, config);
  ExpectTextInside(layout);
  EXPECT_EQ(AllText(layout), "O\nP\nQ\n");
  // The same fit the figure makes: footprint and the three bodies.
  std::vector<Eigen::Vector2d> extent = sim::ObjectFootprint(box);
  for (const Pose2& pose : {Pose2{}, plan.right, plan.left}) {
    for (double sx : {-0.5, 0.5}) {
      for (double sy : {-0.5, 0.5}) {
        extent.push_back(pose *
                         Eigen::Vector2d(sx * robot.body_size_m.x(), sy * robot.body_size_m.y()));
      }
    }
  }
  const FigureFrame frame = FitFigure(extent);
  const Eigen::Vector3i object = PixelAt(dir.File("fig5.png"), frame.ToPixel({0.5725, 0.07}));
  EXPECT_GT(object.x(), 200);  // magenta: red and blue, little green
  EXPECT_GT(object.z(), 200);
  EXPECT_LT(object.y(), 200);
  // Inside P's body, off its heading line: the planned colour, green over white.
  const Eigen::Vector3i p =
      PixelAt(dir.File("fig5.png"), frame.ToPixel(plan.right * Eigen::Vector2d(-0.1, 0.1)));
  EXPECT_GT(p.y(), p.x());
  EXPECT_GT(p.y(), p.z());
  // An empty corner stays white.
  EXPECT_EQ(PixelAt(dir.File("fig5.png"), {2, 2}), Eigen::Vector3i(255, 255, 255));
  std::ifstream svg(dir.File("fig5.svg"));
  std::stringstream text;
  text << svg.rdbuf();
  EXPECT_NE(text.str().find("<svg"), std::string::npos);
}

TEST(DrawGripFigure, WritesBothFormatsAndRejectsAnUnwritablePath) {
  testing::TempDir dir;
  const kinematics::RobotModel robot =
      LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) + "/config/robot/planegrip_quadruped.urdf");
  const sim::ObjectSpec box;
  std::vector<planning::GripFace> faces;
  for (const auto& f : sim::ObjectFaces(box, Pose2{})) {
    if (f.name == "left" || f.name == "right") faces.push_back(io::ToGripFace(f));
  }
  const planning::GripPlan plan =
      planning::PlanGrip(faces, sim::ObjectFootprint(box), Pose2{}, robot, {});
  ASSERT_EQ(plan.status, planning::GripStatus::kOk);
  const FigureLayout layout =
      DrawGripFigure(dir.File("fig10"), plan, faces, sim::ObjectFootprint(box), Pose2{}, robot);
  ExpectTextInside(layout);
  EXPECT_EQ(AllText(layout), "now\nA\nB\nR\n");
  // The same fit the figure makes: footprint, both bodies and the feasible poses.
  std::vector<Eigen::Vector2d> extent = sim::ObjectFootprint(box);
  for (const Pose2& pose : {Pose2{}, plan.X_WR}) {
    for (const auto& p : kinematics::BodyOutline(robot, pose)) extent.push_back(p);
  }
  for (const auto& c : plan.candidates) {
    if (c.feasible) extent.push_back(c.X_WR.position_m);
  }
  const FigureFrame frame = FitFigure(extent);
  const std::string png = dir.File("fig10.png");
  // The object's footprint, magenta, off the line AB.
  const Eigen::Vector3i object = PixelAt(png, frame.ToPixel({0.5725 + 0.06, 0.07}));
  EXPECT_GT(object.x(), 200);
  EXPECT_GT(object.z(), 200);
  EXPECT_LT(object.y(), 200);
  // Inside the start's body (blue over white), and inside R's ahead of the start's
  // (green over white).
  const Eigen::Vector3i now = PixelAt(png, frame.ToPixel({-0.1, 0.1}));
  EXPECT_GT(now.z(), now.x());
  EXPECT_GT(now.z(), now.y());
  const Eigen::Vector3i at_r = PixelAt(png, frame.ToPixel(plan.X_WR * Eigen::Vector2d(0.15, 0.05)));
  EXPECT_GT(at_r.y(), at_r.x());
  EXPECT_GT(at_r.y(), at_r.z());
  // A and B are labelled beside the faces' centres (6 px right and up of the point).
  for (const TextBox& label : layout.text) {
    if (label.text != "A" && label.text != "B") continue;
    const auto& face = faces[label.text == "A" ? plan.face_left : plan.face_right];
    const Eigen::Vector2d at = frame.ToPixel(face.centre_W.head<2>());
    EXPECT_NEAR(label.x_min_px, at.x() + 6, 2.0) << label.text;
    EXPECT_NEAR(label.y_max_px, at.y() - 6, 4.0) << label.text;
  }
  EXPECT_EQ(PixelAt(png, {2, 2}), Eigen::Vector3i(255, 255, 255));
  std::ifstream svg(dir.File("fig10.svg"));
  std::stringstream svg_text;
  svg_text << svg.rdbuf();
  EXPECT_NE(svg_text.str().find("<svg"), std::string::npos);
  EXPECT_THROW(DrawGripFigure(dir.File("no/such/dir/fig"), plan, faces, sim::ObjectFootprint(box),
                              Pose2{}, robot),
               InputError);
}

TEST(DrawMissionFigure, FillsTheTrueBodyAndDrawsTheObjectAndItsPath) {
  testing::TempDir dir;
  const kinematics::RobotModel robot =
      LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) + "/config/robot/planegrip_quadruped.urdf");
  MissionFigure figure;
  figure.true_footprint_W = sim::ObjectFootprint(sim::ObjectSpec{});
  const Pose2 believed{{0.0, 0.0}, 0.0}, truth{{0.01, 0.0}, 0.0};
  figure.poses.push_back({"O", believed, truth});
  figure.object_path_W = {{0.5725, 0.0}, {1.5725, 0.0}};
  const FigureLayout layout = DrawMissionFigure(dir.File("run"), figure, robot);
  ExpectTextInside(layout);
  std::vector<Eigen::Vector2d> extent = figure.true_footprint_W;
  for (const Pose2* p : {&believed, &truth}) {
    for (const auto& c : kinematics::BodyOutline(robot, *p)) extent.push_back(c);
  }
  for (const auto& p : figure.object_path_W) extent.push_back(p);
  const FigureFrame frame = FitFigure(extent, 900, 900);
  const Eigen::Vector3i body = PixelAt(dir.File("run.png"), frame.ToPixel({-0.1, 0.1}));
  EXPECT_GT(body.z(), body.x());  // the true body, filled blue
  EXPECT_LT(body.x(), 250);
  const Eigen::Vector3i object = PixelAt(dir.File("run.png"), frame.ToPixel({0.52, -0.07}));
  EXPECT_GT(object.x(), 200);  // magenta
  EXPECT_LT(object.y(), 200);
  EXPECT_TRUE(std::ifstream(dir.File("run.svg")).good());
}

TEST(DrawBarChart, DrawsBarsProportionalToTheMeans) {
  testing::TempDir dir;
  DrawBarChart(dir.File("bars"), "errors", "mm",
               {{"a", 10.0, 1.0, 5}, {"b", 20.0, 2.0, 5}, {"c", 0.0, 0.0, 0}});
  // Width 400 for three bars: slots of 103.3 px from x = 70; bars from 50 to 410 px high.
  // Just above the axis both bars are drawn; half-way up only the taller one.
  const double slot = (400 - 70 - 20) / 3.0, bottom = 480 - 70, top = 1.15 * 22.0;
  const auto centre = [&](int i) { return 70 + slot * (i + 0.5); };
  const auto y_of = [&](double v) { return bottom - (bottom - 50) * v / top; };
  const Eigen::Vector3i a_low = PixelAt(dir.File("bars.png"), {centre(0) - 10, y_of(5.0)});
  const Eigen::Vector3i a_high = PixelAt(dir.File("bars.png"), {centre(0) - 10, y_of(15.0)});
  const Eigen::Vector3i b_high = PixelAt(dir.File("bars.png"), {centre(1) - 10, y_of(15.0)});
  EXPECT_LT(a_low.x(), 200);                          // filled
  EXPECT_EQ(a_high, Eigen::Vector3i(255, 255, 255));  // above bar a
  EXPECT_LT(b_high.x(), 200);                         // inside bar b
  EXPECT_EQ(PixelAt(dir.File("bars.png"), {centre(2) - 10, y_of(5.0)}),
            Eigen::Vector3i(255, 255, 255));
}

}  // namespace
}  // namespace planegrip::io

namespace planegrip::io {
namespace {

// The trials' Fig. 14 as `trials` draws it: its title ran off the right edge at 14 px.
TEST(DrawBarChart, KeepsTheTrialsTitlesInsideTheCanvas) {
  testing::TempDir dir;
  const std::vector<Bar> bars = {
      {"P", 5.6, 2.0, 30}, {"Q", 10.3, 4.0, 30}, {"R (grip)", 13.2, 5.0, 30}};
  const FigureLayout layout = DrawBarChart(dir.File("fig14"), "robot position errors", "mm", bars);
  ExpectTextInside(layout);
  ASSERT_FALSE(layout.text.empty());
  EXPECT_EQ(layout.text.front().text, "robot position errors (mm, mean and standard deviation)");
  // Shrunk, not wrapped: one line, still legible (at least 10 px of 14: caps over 6 px high).
  EXPECT_GT(layout.text.front().y_max_px - layout.text.front().y_min_px, 6.0);
  // The bar labels and values are all there.
  for (const char* expected : {"P", "Q", "R (grip)", "5.6 (n=30)", "13.2 (n=30)"}) {
    EXPECT_NE(AllText(layout).find(std::string(expected) + "\n"), std::string::npos) << expected;
  }
}

TEST(DrawBarChart, WrapsATitleTooLongToShrinkAndFitsAnUnbreakableOne) {
  testing::TempDir dir;
  const std::string long_title(
      "plane centre errors of every face seen from every observation pose of the mission");
  const FigureLayout wrapped = DrawBarChart(dir.File("long"), long_title, "mm", {{"a", 1, 0, 1}});
  ExpectTextInside(wrapped);
  // Wrapped at spaces into several lines, which together hold every word in order.
  std::string joined;
  size_t lines = 0;
  for (const TextBox& box : wrapped.text) {
    if (joined.size() >= long_title.size()) break;
    joined += (joined.empty() ? "" : " ") + box.text;
    ++lines;
  }
  EXPECT_GT(lines, 1u);
  EXPECT_EQ(joined.substr(0, long_title.size()), long_title);
  const FigureLayout word = DrawBarChart(dir.File("word"), std::string(300, 'x'), "mm",
                                         {{std::string(200, 'y'), 1, 0, 1}});
  ExpectTextInside(word);
}

TEST(DrawMissionFigure, KeepsLabelsAtTheEdgeInsideTheCanvas) {
  testing::TempDir dir;
  const kinematics::RobotModel robot =
      LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) + "/config/robot/planegrip_quadruped.urdf");
  MissionFigure figure;
  figure.true_footprint_W = sim::ObjectFootprint(sim::ObjectSpec{});
  // The right-most and top-most poses carry long names: drawn beside them, they would leave
  // the canvas.
  figure.poses.push_back({"O", Pose2{}, Pose2{}});
  figure.poses.push_back(
      {"a long name at the right edge", Pose2{{0.3, -2.0}, 0.0}, Pose2{{0.3, -2.0}, 0.0}});
  figure.poses.push_back(
      {"a long name at the top edge", Pose2{{2.0, 0.3}, 0.0}, Pose2{{2.0, 0.3}, 0.0}});
  const FigureLayout layout = DrawMissionFigure(dir.File("run"), figure, robot);
  ExpectTextInside(layout);
  EXPECT_NE(AllText(layout).find("a long name at the right edge\n"), std::string::npos);
}

}  // namespace
}  // namespace planegrip::io
