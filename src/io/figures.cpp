#include "planegrip/io/figures.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>

#include "planegrip/core/error.hpp"

namespace planegrip::io {
namespace {

using Draw = std::function<void(cairo_t*, const FigureFrame&)>;

struct Rgb {
  double r, g, b;
};
constexpr Rgb kObject{0.85, 0.10, 0.75}, kRobot{0.20, 0.35, 0.80}, kPlanned{0.10, 0.55, 0.20};
constexpr Rgb kRejected{0.65, 0.65, 0.65}, kInk{0.10, 0.10, 0.10}, kCone{0.95, 0.65, 0.10};

void Colour(cairo_t* cr, Rgb c, double alpha = 1.0) {
  cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
}

void Polygon(cairo_t* cr, const FigureFrame& f, const std::vector<Eigen::Vector2d>& points) {
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d p = f.ToPixel(points[i]);
    i == 0 ? cairo_move_to(cr, p.x(), p.y()) : cairo_line_to(cr, p.x(), p.y());
  }
  cairo_close_path(cr);
}

void Line(cairo_t* cr, const FigureFrame& f, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d pa = f.ToPixel(a), pb = f.ToPixel(b);
  cairo_move_to(cr, pa.x(), pa.y());
  cairo_line_to(cr, pb.x(), pb.y());
  cairo_stroke(cr);
}

constexpr double kFontPx = 14.0, kMinFontPx = 10.0, kTextMarginPx = 4.0;

// The canvas a drawing pass writes on, attached to its cairo context: its size, and where the
// text drawn goes (the first pass records it; the PNG and the SVG draw the same).
struct Canvas {
  int width_px = 0, height_px = 0;
  std::vector<TextBox>* text = nullptr;
};
const cairo_user_data_key_t kCanvasKey{};

// The width `text` covers at the current font: its advance or its ink, whichever is wider.
double TextWidth(cairo_t* cr, const std::string& text) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, text.c_str(), &e);
  return std::max(e.x_advance, e.x_bearing + e.width) - std::min(0.0, e.x_bearing);
}

// Splits `text` at spaces into lines no wider than `room` where a word allows.
std::vector<std::string> WrapText(cairo_t* cr, const std::string& text, double room) {
  std::vector<std::string> lines;
  std::istringstream words(text);
  std::string word, line;
  while (words >> word) {
    const std::string longer = line.empty() ? word : line + " " + word;
    if (!line.empty() && TextWidth(cr, longer) > room) {
      lines.push_back(line);
      line = word;
    } else {
      line = longer;
    }
  }
  if (!line.empty() || lines.empty()) lines.push_back(line);
  return lines;
}

// Draws `text` with its baseline starting at (x, y) px, kept inside the canvas: too wide for
// the room right of x, it is shrunk (to kMinFontPx at most), then wrapped at spaces (further
// lines below), then moved in from the edges. Records each line's ink box.
void Text(cairo_t* cr, double x, double y, const std::string& text) {
  const auto* canvas = static_cast<const Canvas*>(cairo_get_user_data(cr, &kCanvasKey));
  const double width = canvas->width_px, height = canvas->height_px;
  const double room = width - kTextMarginPx - std::max(x, kTextMarginPx);
  const double full_room = width - 2 * kTextMarginPx;
  cairo_save(cr);
  cairo_set_font_size(cr, kFontPx);
  const double natural = TextWidth(cr, text);
  std::vector<std::string> lines = {text};
  if (natural > room) {
    const double size = std::max(kMinFontPx, kFontPx * room / natural);
    cairo_set_font_size(cr, size);
    if (TextWidth(cr, text) > full_room) lines = WrapText(cr, text, full_room);
    // A word wider than the whole canvas: shrink until the widest line fits (glyph hinting
    // makes widths not quite proportional to the size, so measure again).
    for (double fitted = size; fitted > 1.0;) {
      double widest = 0.0;
      for (const auto& line : lines) widest = std::max(widest, TextWidth(cr, line));
      if (widest <= full_room) break;
      fitted *= 0.98 * full_room / widest;
      cairo_set_font_size(cr, fitted);
    }
  }
  cairo_font_extents_t font;
  cairo_font_extents(cr, &font);
  const double line_px = font.height;
  // The block's vertical room: its first ascent to its last descent.
  const double block_top = y - font.ascent,
               block_bottom = y + (lines.size() - 1) * line_px + font.descent;
  double dy = 0.0;
  if (block_bottom + dy > height - kTextMarginPx) dy = height - kTextMarginPx - block_bottom;
  if (block_top + dy < kTextMarginPx) dy = kTextMarginPx - block_top;
  for (size_t i = 0; i < lines.size(); ++i) {
    cairo_text_extents_t e;
    cairo_text_extents(cr, lines[i].c_str(), &e);
    double line_x = x;
    line_x = std::min(line_x, width - kTextMarginPx - e.x_bearing - e.width);
    line_x = std::max(line_x, kTextMarginPx - e.x_bearing);
    const double line_y = y + dy + i * line_px;
    cairo_move_to(cr, line_x, line_y);
    cairo_show_text(cr, lines[i].c_str());
    if (canvas->text != nullptr) {
      canvas->text->push_back({lines[i], line_x + e.x_bearing, line_y + e.y_bearing,
                               line_x + e.x_bearing + e.width, line_y + e.y_bearing + e.height});
    }
  }
  cairo_restore(cr);
}

void Label(cairo_t* cr, const FigureFrame& f, const Eigen::Vector2d& at, const std::string& text) {
  const Eigen::Vector2d p = f.ToPixel(at);
  Colour(cr, kInk);
  Text(cr, p.x() + 6, p.y() - 6, text);
}

void DrawRobot(cairo_t* cr, const FigureFrame& f, const kinematics::RobotModel& robot,
               const Pose2& X_WB, Rgb colour, const std::string& name) {
  Colour(cr, colour, 0.18);
  Polygon(cr, f, kinematics::BodyOutline(robot, X_WB));
  cairo_fill_preserve(cr);
  Colour(cr, colour);
  cairo_set_line_width(cr, 1.5);
  cairo_stroke(cr);
  Line(cr, f, X_WB.position_m, X_WB * Eigen::Vector2d(0.5 * robot.body_size_m.x() + 0.05, 0.0));
  Label(cr, f, X_WB.position_m, name);
}

void Footprint(cairo_t* cr, const FigureFrame& f, const std::vector<Eigen::Vector2d>& footprint) {
  if (footprint.size() < 3) return;
  Colour(cr, kObject, 0.35);
  Polygon(cr, f, footprint);
  cairo_fill_preserve(cr);
  Colour(cr, kObject);
  cairo_set_line_width(cr, 2.0);
  cairo_stroke(cr);
}

// Renders `draw` into prefix.png and prefix.svg; returns what it drew.
FigureLayout Render(const std::string& prefix, const FigureFrame& frame, const Draw& draw) {
  FigureLayout layout{frame.width_px, frame.height_px, {}};
  bool first_pass = true;
  const auto paint = [&](cairo_surface_t* surface) {
    cairo_t* cr = cairo_create(surface);
    Canvas canvas{frame.width_px, frame.height_px, first_pass ? &layout.text : nullptr};
    first_pass = false;
    cairo_set_user_data(cr, &kCanvasKey, &canvas, nullptr);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, kFontPx);
    draw(cr, frame);
    cairo_destroy(cr);
  };
  cairo_surface_t* png =
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, frame.width_px, frame.height_px);
  paint(png);
  const std::string png_path = prefix + ".png";
  const cairo_status_t status = cairo_surface_write_to_png(png, png_path.c_str());
  cairo_surface_destroy(png);
  if (status != CAIRO_STATUS_SUCCESS) {
    throw InputError(png_path + ": cannot write (" + cairo_status_to_string(status) + ")");
  }
  const std::string svg_path = prefix + ".svg";
  cairo_surface_t* svg =
      cairo_svg_surface_create(svg_path.c_str(), frame.width_px, frame.height_px);
  if (cairo_surface_status(svg) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(svg);
    throw InputError(svg_path + ": cannot write");
  }
  paint(svg);
  cairo_surface_finish(svg);
  const cairo_status_t svg_status = cairo_surface_status(svg);
  cairo_surface_destroy(svg);
  if (svg_status != CAIRO_STATUS_SUCCESS) throw InputError(svg_path + ": cannot write");
  return layout;
}

}  // namespace

Eigen::Vector2d FigureFrame::ToPixel(const Eigen::Vector2d& p_W) const {
  // +X up, +Y to the left, as the paper's top views.
  const Eigen::Vector2d d = p_W - centre_W;
  return {0.5 * width_px - scale_px_per_m * d.y(), 0.5 * height_px - scale_px_per_m * d.x()};
}

FigureFrame FitFigure(const std::vector<Eigen::Vector2d>& points_W, int width_px, int height_px) {
  FigureFrame frame;
  frame.width_px = width_px;
  frame.height_px = height_px;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const auto& p : points_W) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  if (points_W.empty()) lo = hi = Eigen::Vector2d::Zero();
  frame.centre_W = 0.5 * (lo + hi);
  const double span_x = std::max(hi.x() - lo.x(), 0.1), span_y = std::max(hi.y() - lo.y(), 0.1);
  frame.scale_px_per_m = 0.85 * std::min(height_px / span_x, width_px / span_y);
  return frame;
}

FigureLayout DrawObservationFigure(const std::string& prefix, const planning::ObservationPlan& plan,
                                   const std::vector<Eigen::Vector2d>& footprint_W,
                                   const Pose2& start, const kinematics::RobotModel& robot,
                                   const planning::ObservationPlannerConfig& config) {
  std::vector<Eigen::Vector2d> extent = footprint_W;
  std::vector<Pose2> poses = {start};
  if (plan.status == planning::ObservationStatus::kOk ||
      plan.status == planning::ObservationStatus::kViewCheckFailed) {
    poses.push_back(plan.right);
    poses.push_back(plan.left);
  }
  for (const Pose2& pose : poses) {
    for (const auto& p : kinematics::BodyOutline(robot, pose)) extent.push_back(p);
  }
  const FigureFrame frame = FitFigure(extent);
  const double cone = 1.3 * std::max(plan.d_m, 0.3);
  return Render(prefix, frame, [&](cairo_t* cr, const FigureFrame& f) {
    Footprint(cr, f, footprint_W);
    const char* names[] = {"O", "P", "Q"};
    for (size_t i = 0; i < poses.size(); ++i) {
      const Pose2& pose = poses[i];
      const Eigen::Vector2d sensor = pose * Eigen::Vector2d(config.sensor_forward_m, 0.0);
      Colour(cr, kCone, 0.25);
      const double h = config.half_horizontal_fov_rad;
      Polygon(
          cr, f,
          {sensor,
           sensor + cone * Eigen::Vector2d(std::cos(pose.yaw_rad - h), std::sin(pose.yaw_rad - h)),
           sensor +
               cone * Eigen::Vector2d(std::cos(pose.yaw_rad + h), std::sin(pose.yaw_rad + h))});
      cairo_fill(cr);
      DrawRobot(cr, f, robot, pose, i == 0 ? kRobot : kPlanned, names[i]);
    }
  });
}

FigureLayout DrawGripFigure(const std::string& prefix, const planning::GripPlan& plan,
                            const std::vector<planning::GripFace>& faces,
                            const std::vector<Eigen::Vector2d>& footprint_W, const Pose2& current,
                            const kinematics::RobotModel& robot) {
  std::vector<Eigen::Vector2d> extent = footprint_W;
  for (const auto& p : kinematics::BodyOutline(robot, current)) extent.push_back(p);
  if (plan.status == planning::GripStatus::kOk) {
    for (const auto& p : kinematics::BodyOutline(robot, plan.X_WR)) extent.push_back(p);
  }
  for (const auto& c : plan.candidates) {
    if (c.feasible) extent.push_back(c.X_WR.position_m);
  }
  const FigureFrame frame = FitFigure(extent);
  return Render(prefix, frame, [&](cairo_t* cr, const FigureFrame& f) {
    Footprint(cr, f, footprint_W);
    for (const auto& c : plan.candidates) {
      const Eigen::Vector2d p = f.ToPixel(c.X_WR.position_m);
      Colour(cr, c.feasible ? kPlanned : kRejected);
      cairo_arc(cr, p.x(), p.y(), c.feasible ? 3.5 : 1.5, 0, 2 * M_PI);
      cairo_fill(cr);
    }
    DrawRobot(cr, f, robot, current, kRobot, "now");
    if (plan.status != planning::GripStatus::kOk) return;
    const Eigen::Vector2d a = faces[plan.face_left].centre_W.head<2>();
    const Eigen::Vector2d b = faces[plan.face_right].centre_W.head<2>();
    Colour(cr, kInk);
    cairo_set_line_width(cr, 1.0);
    Line(cr, f, a, b);  // AB
    const double dashes[] = {6.0, 4.0};
    cairo_set_dash(cr, dashes, 2, 0);
    const Eigen::Vector2d c = 0.5 * (a + b), along = Rotation2(M_PI / 2) * (b - a).normalized();
    Line(cr, f, c - 1.2 * along, c + 1.2 * along);  // f
    cairo_set_dash(cr, nullptr, 0, 0);
    // Each face's friction cone about its inward normal, 60 mm deep: the squeeze line AB
    // must run inside both (half-angle atan(mu / safety), as the planner had it).
    const double half = plan.friction.margin_rad + plan.friction.deviation_rad;
    if (half > 0.0 && half < M_PI / 2) {
      for (int face : {plan.face_left, plan.face_right}) {
        const Eigen::Vector2d apex = faces[face].centre_W.head<2>();
        const Eigen::Vector2d in = -faces[face].normal_W.head<2>().normalized();
        const std::vector<Eigen::Vector2d> cone = {apex, apex + 0.06 * (Rotation2(half) * in),
                                                   apex + 0.06 * (Rotation2(-half) * in)};
        Colour(cr, kPlanned, 0.25);
        Polygon(cr, f, cone);
        cairo_fill(cr);
      }
    }
    Label(cr, f, a, "A"), Label(cr, f, b, "B");
    DrawRobot(cr, f, robot, plan.X_WR, kPlanned, "R");
    // The arms' postures: hip, elbow, wrist, tip, from the chain's forward kinematics.
    for (const auto& [leg, q] : {std::make_pair(robot.left_hand, plan.q_left),
                                 std::make_pair(robot.right_hand, plan.q_right)}) {
      const kinematics::LegModel& model = robot.legs[leg];
      const Eigen::Vector2d heading(std::cos(q[0]), std::sin(q[0]));
      const Eigen::Vector2d hip = model.p_BH.head<2>();
      const Eigen::Vector2d elbow = hip + model.upper_arm_m * std::cos(q[1]) * heading;
      const Eigen::Vector2d wrist = elbow + model.forearm_m * std::cos(q[1] + q[2]) * heading;
      const Eigen::Vector2d tip = kinematics::ForwardKinematics(model, q).translation().head<2>();
      Colour(cr, kPlanned);
      cairo_set_line_width(cr, 3.0);
      const std::vector<Eigen::Vector2d> chain = {hip, elbow, wrist, tip};
      for (size_t i = 0; i + 1 < chain.size(); ++i) {
        Line(cr, f, plan.X_WR * chain[i], plan.X_WR * chain[i + 1]);
      }
    }
  });
}

FigureLayout DrawMissionFigure(const std::string& prefix, const MissionFigure& figure,
                               const kinematics::RobotModel& robot) {
  std::vector<Eigen::Vector2d> points = figure.true_footprint_W;
  for (const auto& pose : figure.poses) {
    for (const Pose2* p : {&pose.believed, &pose.truth}) {
      for (const auto& c : kinematics::BodyOutline(robot, *p)) points.push_back(c);
    }
  }
  for (const auto& p : figure.object_path_W) points.push_back(p);
  const FigureFrame frame = FitFigure(points, 900, 900);
  return Render(prefix, frame, [&](cairo_t* cr, const FigureFrame& f) {
    Footprint(cr, f, figure.true_footprint_W);
    Colour(cr, kPlanned);
    cairo_set_line_width(cr, 2.0);
    for (const auto& outline : figure.fused_outlines_W) {
      if (outline.size() < 2) continue;
      Polygon(cr, f, outline);
      cairo_stroke(cr);
    }
    if (figure.footprint_bound_W.size() >= 3) {  // where the unseen part can be, dashed
      const double dashes[] = {6.0, 4.0};
      cairo_set_line_width(cr, 1.0);
      cairo_set_dash(cr, dashes, 2, 0);
      Polygon(cr, f, figure.footprint_bound_W);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
    }
    for (const auto& pose : figure.poses) {
      // The truth filled, the belief outlined, and the error between them.
      Colour(cr, kRobot, 0.25);
      Polygon(cr, f, kinematics::BodyOutline(robot, pose.truth));
      cairo_fill(cr);
      Colour(cr, kRobot);
      cairo_set_line_width(cr, 1.5);
      Polygon(cr, f, kinematics::BodyOutline(robot, pose.believed));
      cairo_stroke(cr);
      Line(cr, f, pose.believed.position_m,
           pose.believed * Eigen::Vector2d(0.5 * robot.body_size_m.x() + 0.05, 0.0));
      Colour(cr, kObject);
      Line(cr, f, pose.believed.position_m, pose.truth.position_m);
      Label(cr, f, pose.believed.position_m, pose.name);
    }
    if (figure.object_path_W.size() >= 2) {
      Colour(cr, kCone);
      cairo_set_line_width(cr, 2.5);
      for (size_t i = 0; i + 1 < figure.object_path_W.size(); ++i) {
        Line(cr, f, figure.object_path_W[i], figure.object_path_W[i + 1]);
      }
      Label(cr, f, figure.object_path_W.back(), "carried");
    }
    Colour(cr, kInk);
    Text(cr, 12, 22,
         "object (magenta), fused planes (green) and the footprint's bound (dashed), robot "
         "believed (outline) and true (filled)");
  });
}

FigureLayout DrawBarChart(const std::string& prefix, const std::string& title,
                          const std::string& unit, const std::vector<Bar>& bars) {
  FigureFrame frame;
  frame.width_px = std::max(400, 90 * static_cast<int>(bars.size()) + 120);
  frame.height_px = 480;
  double top = 0.0;
  for (const Bar& b : bars) {
    if (b.count > 0) top = std::max(top, b.mean + b.std);
  }
  top = top > 0.0 ? 1.15 * top : 1.0;
  return Render(prefix, frame, [&](cairo_t* cr, const FigureFrame& f) {
    const double left = 70, bottom = f.height_px - 70.0, plot_h = bottom - 50.0;
    const double slot = (f.width_px - left - 20.0) / std::max<size_t>(1, bars.size());
    const auto y_of = [&](double v) { return bottom - plot_h * v / top; };
    Colour(cr, kInk);
    cairo_set_line_width(cr, 1.0);
    cairo_move_to(cr, left, 40);
    cairo_line_to(cr, left, bottom);
    cairo_line_to(cr, f.width_px - 10.0, bottom);
    cairo_stroke(cr);
    Text(cr, 12, 28, title + " (" + unit + ", mean and standard deviation)");
    for (int t = 0; t <= 4; ++t) {
      const double v = top * t / 4.0;
      char text[32];
      std::snprintf(text, sizeof text, "%.1f", v);
      Text(cr, 12, y_of(v) + 5, text);
    }
    for (size_t i = 0; i < bars.size(); ++i) {
      const Bar& b = bars[i];
      const double x = left + slot * (i + 0.2), w = slot * 0.6;
      Colour(cr, kInk);
      Text(cr, x, bottom + 20, b.label);
      if (b.count == 0) {
        Text(cr, x, bottom - 10, "n/a");
        continue;
      }
      Colour(cr, kRobot, 0.6);
      cairo_rectangle(cr, x, y_of(b.mean), w, bottom - y_of(b.mean));
      cairo_fill(cr);
      Colour(cr, kInk);
      const double cx = x + 0.5 * w;
      cairo_move_to(cr, cx, y_of(std::max(0.0, b.mean - b.std)));
      cairo_line_to(cr, cx, y_of(b.mean + b.std));
      cairo_stroke(cr);
      char text[48];
      std::snprintf(text, sizeof text, "%.1f (n=%d)", b.mean, b.count);
      Text(cr, x, y_of(b.mean + b.std) - 6, text);
    }
  });
}

}  // namespace planegrip::io
