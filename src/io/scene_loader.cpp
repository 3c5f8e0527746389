#include "planegrip/io/scene_loader.hpp"

#include <filesystem>
#include <limits>

#include "planegrip/sim/depth_sensor.hpp"
#include "yaml_section.hpp"

namespace planegrip::io {
namespace {

using internal::LoadYamlFile;
using internal::Section;
constexpr double kDeg = M_PI / 180.0;
// Limits of a scene (docs/scenes.md): an object at most 5 m across with at most 200
// vertices, placed (as the robot) within 100 m of the origin.
constexpr double kMaxObjectM = 5.0, kMaxPlaceM = 100.0;
constexpr size_t kMaxVertices = 200;
constexpr double kMinThicknessM = 0.005;  // 5 mm: a sheet of cardboard, not of paper

std::vector<double> Numbers(const Section& section, const std::string& key, size_t count) {
  const std::vector<double> values = section.Get<std::vector<double>>(key);
  if (values.size() != count) {
    throw InputError(section.file() + ": key '" + section.Name(key) + "' must have " +
                     std::to_string(count) + " numbers");
  }
  for (double v : values) {
    if (!std::isfinite(v)) {
      throw InputError(section.file() + ": key '" + section.Name(key) + "' must be finite");
    }
  }
  return values;
}

}  // namespace

sim::Scene LoadScene(const std::string& path) { return LoadSceneSettings(path).scene; }

namespace {

// Runs a module's ValidateConfig, naming the scene file and section in its message.
template <typename Config>
void Validate(const std::string& path, const std::string& section, const Config& config) {
  try {
    ValidateConfig(config);
  } catch (const InputError& e) {
    throw InputError(path + ": '" + section + "': " + e.what());
  }
}

std::string Beside(const std::string& scene_path, const std::string& file) {
  const std::filesystem::path p(file);
  if (p.is_absolute()) return file;
  return (std::filesystem::path(scene_path).parent_path() / p).lexically_normal().string();
}

void ReadRunSettings(const std::string& path, const Section& top, SceneSettings* settings) {
  if (top.Has("sensor")) {
    settings->sensor_file = Beside(path, top.Get<std::string>("sensor"));
    if (!std::filesystem::exists(settings->sensor_file)) {
      throw InputError(path + ": key 'sensor': no such file " + settings->sensor_file);
    }
  }
  if (top.Has("noise")) {
    const Section n(path, "noise", top.Child("noise"),
                    {"enabled", "constant_sigma_m", "relative_sigma", "min_range_m", "max_range_m",
                     "grazing_limit_deg", "edge_jump_m", "flying_pixel_probability"});
    sim::TofNoiseConfig& c = settings->noise;
    n.Read("enabled", &c.enabled);
    n.Read("constant_sigma_m", &c.constant_sigma_m);
    n.Read("relative_sigma", &c.relative_sigma);
    n.Read("min_range_m", &c.min_range_m);
    n.Read("max_range_m", &c.max_range_m);
    if (n.Has("grazing_limit_deg")) c.grazing_limit_rad = n.Get<double>("grazing_limit_deg") * kDeg;
    n.Read("edge_jump_m", &c.edge_jump_m);
    n.Read("flying_pixel_probability", &c.flying_pixel_probability);
    try {
      sim::SimulatedDepthSensor check(sensor::CameraFromFov(224, 171, 1.0, 0.8), c);
    } catch (const InputError& e) {
      throw InputError(path + ": 'noise': " + e.what());
    }
  }
  if (top.Has("slip")) {
    const Section n(path, "slip", top.Child("slip"),
                    {"distance_scale_sigma", "turn_scale_sigma", "drift_sigma_deg_per_m",
                     "turn_offset_sigma_deg"});
    sim::SlipConfig& c = settings->slip;
    n.Read("distance_scale_sigma", &c.distance_scale_sigma);
    n.Read("turn_scale_sigma", &c.turn_scale_sigma);
    if (n.Has("drift_sigma_deg_per_m"))
      c.drift_sigma_rad_per_m = n.Get<double>("drift_sigma_deg_per_m") * kDeg;
    if (n.Has("turn_offset_sigma_deg"))
      c.turn_offset_sigma_rad = n.Get<double>("turn_offset_sigma_deg") * kDeg;
    Validate(path, "slip", c);
  }
  mission::MissionConfig& m = settings->mission;
  if (top.Has("mission")) {
    const Section n(
        path, "mission", top.Child("mission"),
        {"order", "pose_correction", "back_offs", "squeeze_force_n", "approach_clearance_m",
         "reach_past_m", "lift_m", "carry_m", "pregrip_views", "pregrip_repeat_above_m",
         "pregrip_repeat_above_deg", "believed_friction", "friction_safety", "believed_mass_kg",
         "further_views", "grip_through_centre"});
    if (n.Has("order")) {
      const std::string order = n.Get<std::string>("order");
      if (order != "OPQ" && order != "OQP") {
        throw InputError(path + ": key 'mission.order' must be OPQ or OQP, not '" + order + "'");
      }
      m.right_first = order == "OPQ";
    }
    n.Read("pose_correction", &m.correct_poses);
    n.Read("back_offs", &m.max_back_offs);
    if (m.max_back_offs < 0 || m.max_back_offs > 5) {
      throw InputError(path + ": key 'mission.back_offs' must be in 0..5");
    }
    n.Read("squeeze_force_n", &m.motion.squeeze_force_n);
    n.Read("approach_clearance_m", &m.grip.approach_clearance_m);
    n.Read("reach_past_m", &m.grip.reach_past_m);
    n.Read("lift_m", &m.grip.lift_m);
    n.Read("carry_m", &m.motion.carry_m);
    n.Read("believed_friction", &m.grip.friction);
    n.Read("friction_safety", &m.grip.friction_safety);
    n.Read("believed_mass_kg", &m.grip.believed_mass_kg);
    n.Read("pregrip_views", &m.pregrip.max_views);
    n.Read("pregrip_repeat_above_m", &m.pregrip.repeat_above_m);
    if (n.Has("pregrip_repeat_above_deg")) {
      m.pregrip.repeat_above_rad = n.Get<double>("pregrip_repeat_above_deg") * M_PI / 180.0;
    }
    n.Read("further_views", &m.further.max_views);
    n.Read("grip_through_centre", &m.grip_through_centre);
    Validate(path, "mission", m.pregrip);
    Validate(path, "mission", m.further);
    Validate(path, "mission", m.grip);
    Validate(path, "mission", m.motion);
  }
  if (top.Has("physics")) {
    const Section n(
        path, "physics", top.Child("physics"),
        {"timestep_s", "servo_stiffness_nm_per_rad", "clearance_m", "slip_m", "max_tilt_deg"});
    sim::PhysicsConfig& c = settings->physics;
    n.Read("timestep_s", &c.timestep_s);
    n.Read("servo_stiffness_nm_per_rad", &c.servo_stiffness_nm_per_rad);
    n.Read("clearance_m", &c.clearance_m);
    n.Read("slip_m", &c.slip_m);
    if (n.Has("max_tilt_deg")) c.max_tilt_rad = n.Get<double>("max_tilt_deg") * M_PI / 180.0;
    Validate(path, "physics", c);
    // The controller knows its servos: the squeeze is computed for the same stiffness.
    m.motion.servo_stiffness_nm_per_rad = c.servo_stiffness_nm_per_rad;
  }
}

}  // namespace

SceneSettings LoadSceneSettings(const std::string& path) {
  const YAML::Node root = LoadYamlFile(path);
  const Section top(
      path, "", root,
      {"name", "object", "robot", "seed", "sensor", "noise", "slip", "mission", "physics"});
  SceneSettings settings;
  ReadRunSettings(path, top, &settings);
  sim::Scene& scene = settings.scene;
  scene.name = std::filesystem::path(path).stem().string();
  top.Read("name", &scene.name);
  if (top.Has("seed")) {
    const long long seed = top.Get<long long>("seed");
    if (seed < 0 || seed > 0xffffffffLL) {
      throw InputError(path + ": key 'seed' must be in 0..4294967295");
    }
    scene.seed = static_cast<unsigned>(seed);
  }
  if (!top.Has("object")) throw InputError(path + ": missing key 'object'");
  const Section object(
      path, "object", top.Child("object"),
      {"shape", "size_m", "prism", "vertices_m", "position_m", "yaw_deg", "mass_kg", "friction"});
  sim::ObjectSpec& spec = scene.object;
  const std::string shape = object.Get<std::string>("shape");
  const auto require_only = [&](const char* key, const char* for_shape) {
    if (object.Has(key)) {
      throw InputError(path + ": key 'object." + key + "' is only for shape " + for_shape);
    }
  };
  if (shape == "box") {
    spec.shape = sim::ObjectShape::kBox;
    require_only("prism", "prism");
    require_only("vertices_m", "polyhedron");
    if (object.Has("size_m")) {
      const std::vector<double> size = Numbers(object, "size_m", 3);
      for (double v : size) {
        if (!(v > 0.0 && v <= kMaxObjectM)) {
          throw InputError(path + ": key 'object.size_m' must be in (0, " +
                           Section::Number(kMaxObjectM) + "] m");
        }
      }
      spec.size_m = {size[0], size[1], size[2]};
    }
  } else if (shape == "prism") {
    spec.shape = sim::ObjectShape::kPrism;
    require_only("size_m", "box");
    require_only("vertices_m", "polyhedron");
    if (!object.Has("prism")) throw InputError(path + ": missing key 'object.prism'");
    const Section prism(path, "object.prism", object.Child("prism"),
                        {"sides", "circumradius_m", "height_m"});
    prism.Read("sides", &spec.sides);
    if (spec.sides < 3 || spec.sides > 64) {
      throw InputError(path + ": key 'object.prism.sides' must be in 3..64");
    }
    if (prism.Has("circumradius_m")) spec.circumradius_m = prism.Positive("circumradius_m");
    if (prism.Has("height_m")) spec.height_m = prism.Positive("height_m");
  } else if (shape == "polyhedron") {
    spec.shape = sim::ObjectShape::kPolyhedron;
    require_only("size_m", "box");
    require_only("prism", "prism");
    const YAML::Node points = object.Child("vertices_m");
    if (!points || !points.IsSequence() || points.size() < 4 || points.size() > kMaxVertices) {
      throw InputError(path + ": key 'object.vertices_m' must list 4 to " +
                       std::to_string(kMaxVertices) + " points");
    }
    for (size_t i = 0; i < points.size(); ++i) {
      std::vector<double> p;
      try {
        p = points[i].as<std::vector<double>>();
      } catch (const YAML::Exception&) {
      }
      const auto within = [](double v) { return std::isfinite(v) && std::abs(v) <= kMaxObjectM; };
      if (p.size() != 3 || !within(p[0]) || !within(p[1]) || !within(p[2]) || p[2] < 0.0) {
        throw InputError(path + ": key 'object.vertices_m' point " + std::to_string(i) +
                         " must be [x, y, z] in metres, each within " +
                         Section::Number(kMaxObjectM) + " m, z >= 0");
      }
      spec.vertices_m.emplace_back(p[0], p[1], p[2]);
      for (size_t j = 0; j < i; ++j) {
        if (spec.vertices_m[j] == spec.vertices_m[i]) {
          throw InputError(path + ": key 'object.vertices_m' point " + std::to_string(i) +
                           " repeats point " + std::to_string(j));
        }
      }
    }
    // A solid, not a sheet or a stick: its hull has faces, and is at least kMinThicknessM
    // thick across each (the widths along the faces' normals).
    const sim::ConvexSolid solid = sim::ObjectSolid(spec);
    double thinnest = solid.planes.size() >= 4 ? std::numeric_limits<double>::infinity() : 0.0;
    for (const Eigen::Vector4d& plane : solid.planes) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const Eigen::Vector3d& v : spec.vertices_m) {
        const double along = plane.head<3>().dot(v);
        lo = std::min(lo, along), hi = std::max(hi, along);
      }
      thinnest = std::min(thinnest, hi - lo);
    }
    if (!(thinnest >= kMinThicknessM)) {
      throw InputError(path + ": key 'object.vertices_m' spans no solid: its hull is " +
                       Section::Number(1e3 * thinnest) + " mm thick (coplanar or collinear " +
                       "points?), at least " + Section::Number(1e3 * kMinThicknessM) + " mm");
    }
  } else {
    throw InputError(path + ": key 'object.shape' must be box, prism or polyhedron, not '" + shape +
                     "'");
  }
  if (object.Has("position_m")) {
    const std::vector<double> p = Numbers(object, "position_m", 2);
    if (std::abs(p[0]) > kMaxPlaceM || std::abs(p[1]) > kMaxPlaceM) {
      throw InputError(path + ": key 'object.position_m' must be within " +
                       Section::Number(kMaxPlaceM) + " m of the origin");
    }
    spec.X_WO.position_m = {p[0], p[1]};
  }
  if (object.Has("yaw_deg")) spec.X_WO.yaw_rad = object.Within("yaw_deg", -360.0, 360.0) * kDeg;
  // From a sheet of paper to far more than two hands lift; from ice to rubber on rubber.
  if (object.Has("mass_kg")) spec.mass_kg = object.Within("mass_kg", 0.001, 100.0);
  if (object.Has("friction")) spec.friction = object.Within("friction", 0.01, 5.0);

  if (top.Has("robot")) {
    const Section robot(path, "robot", top.Child("robot"), {"start", "description"});
    if (robot.Has("description")) {
      settings.robot_file = Beside(path, robot.Get<std::string>("description"));
      if (!std::filesystem::exists(settings.robot_file)) {
        throw InputError(path + ": key 'robot.description': no such file " + settings.robot_file);
      }
    }
    if (robot.Has("start")) {
      const Section start(path, "robot.start", robot.Child("start"), {"x_m", "y_m", "yaw_deg"});
      if (start.Has("x_m"))
        scene.robot_start.position_m.x() = start.Within("x_m", -kMaxPlaceM, kMaxPlaceM);
      if (start.Has("y_m"))
        scene.robot_start.position_m.y() = start.Within("y_m", -kMaxPlaceM, kMaxPlaceM);
      if (start.Has("yaw_deg"))
        scene.robot_start.yaw_rad = start.Within("yaw_deg", -360.0, 360.0) * kDeg;
    }
  }
  return settings;
}

}  // namespace planegrip::io
