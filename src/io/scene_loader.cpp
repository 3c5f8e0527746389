#include "planegrip/io/scene_loader.hpp"

#include <filesystem>

#include "yaml_section.hpp"

namespace planegrip::io {
namespace {

using internal::LoadYamlFile;
using internal::Section;
constexpr double kDeg = M_PI / 180.0;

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

sim::Scene LoadScene(const std::string& path) {
  const YAML::Node root = LoadYamlFile(path);
  const Section top(path, "", root, {"name", "object", "robot", "seed"});
  sim::Scene scene;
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
  const Section object(path, "object", top.Child("object"),
                       {"shape", "size_m", "prism", "vertices_m", "position_m", "yaw_deg",
                        "mass_kg", "friction"});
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
        if (!(v > 0.0)) throw InputError(path + ": key 'object.size_m' must be positive");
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
    if (!points || !points.IsSequence() || points.size() < 4) {
      throw InputError(path + ": key 'object.vertices_m' must list at least 4 points");
    }
    for (size_t i = 0; i < points.size(); ++i) {
      std::vector<double> p;
      try {
        p = points[i].as<std::vector<double>>();
      } catch (const YAML::Exception&) {
      }
      if (p.size() != 3 || !std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]) ||
          p[2] < 0.0) {
        throw InputError(path + ": key 'object.vertices_m' point " + std::to_string(i) +
                         " must be [x, y, z] with z >= 0");
      }
      spec.vertices_m.emplace_back(p[0], p[1], p[2]);
    }
  } else {
    throw InputError(path + ": key 'object.shape' must be box, prism or polyhedron, not '" +
                     shape + "'");
  }
  if (object.Has("position_m")) {
    const std::vector<double> p = Numbers(object, "position_m", 2);
    spec.X_WO.position_m = {p[0], p[1]};
  }
  if (object.Has("yaw_deg")) spec.X_WO.yaw_rad = object.Get<double>("yaw_deg") * kDeg;
  if (object.Has("mass_kg")) spec.mass_kg = object.Positive("mass_kg");
  if (object.Has("friction")) spec.friction = object.Positive("friction");

  if (top.Has("robot")) {
    const Section robot(path, "robot", top.Child("robot"), {"start"});
    if (robot.Has("start")) {
      const Section start(path, "robot.start", robot.Child("start"), {"x_m", "y_m", "yaw_deg"});
      start.Read("x_m", &scene.robot_start.position_m.x());
      start.Read("y_m", &scene.robot_start.position_m.y());
      if (start.Has("yaw_deg")) scene.robot_start.yaw_rad = start.Get<double>("yaw_deg") * kDeg;
    }
  }
  return scene;
}

}  // namespace planegrip::io
