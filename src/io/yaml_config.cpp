#include "planegrip/io/yaml_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

#include "planegrip/core/error.hpp"
#include "yaml_section.hpp"

namespace planegrip::io {
namespace {

using internal::LoadYamlFile;
using internal::Section;
constexpr double kDeg = M_PI / 180.0;

sensor::DepthNoiseModel ReadNoise(const Section& noise) {
  sensor::DepthNoiseModel model;
  noise.Read("constant_m", &model.constant_m);
  noise.Read("linear", &model.linear);
  noise.Read("quadratic_per_m", &model.quadratic_per_m);
  return model;
}

}  // namespace

sensor::DepthSensorConfig LoadDepthSensorConfig(const std::string& path) {
  const YAML::Node root = LoadYamlFile(path);
  const Section top(path, "", root, {"camera", "depth_scale_m", "noise", "name"});
  if (!top.Has("camera")) throw InputError(path + ": missing key 'camera'");
  const Section cam(path, "camera", top.Child("camera"),
                    {"width_px", "height_px", "fx_px", "fy_px", "cx_px", "cy_px",
                     "horizontal_fov_deg", "vertical_fov_deg"});
  sensor::DepthSensorConfig config;
  const int width = cam.Get<int>("width_px"), height = cam.Get<int>("height_px");
  const bool has_fov = cam.Has("horizontal_fov_deg") || cam.Has("vertical_fov_deg");
  const bool has_f = cam.Has("fx_px") || cam.Has("fy_px") || cam.Has("cx_px") || cam.Has("cy_px");
  if (has_fov == has_f) {
    throw InputError(path +
                     ": camera needs either fx_px, fy_px, cx_px, cy_px or "
                     "horizontal_fov_deg, vertical_fov_deg (exactly one of the two)");
  }
  if (has_fov) {
    try {
      config.camera =
          sensor::CameraFromFov(width, height, cam.Get<double>("horizontal_fov_deg") * kDeg,
                                cam.Get<double>("vertical_fov_deg") * kDeg);
    } catch (const InputError& e) {
      throw InputError(path + ": " + e.what());
    }
  } else {
    config.camera.width_px = width;
    config.camera.height_px = height;
    config.camera.fx_px = cam.Positive("fx_px");
    config.camera.fy_px = cam.Positive("fy_px");
    config.camera.cx_px = cam.Get<double>("cx_px");
    config.camera.cy_px = cam.Get<double>("cy_px");
  }
  sensor::ValidateCamera(config.camera, path.c_str());
  if (top.Has("depth_scale_m")) config.depth_scale_m = top.Positive("depth_scale_m");
  if (top.Has("noise")) {
    config.noise = ReadNoise(
        Section(path, "noise", top.Child("noise"), {"constant_m", "linear", "quadratic_per_m"}));
    config.has_noise = true;
  }
  return config;
}

perception::PlaneDetectorConfig LoadDetectorConfig(const std::string& path,
                                                   const perception::PlaneDetectorConfig& base) {
  const YAML::Node root = LoadYamlFile(path);
  const Section top(path, "", root, {"detector"});
  if (!top.Has("detector")) throw InputError(path + ": missing key 'detector'");
  const Section d(
      path, "detector", top.Child("detector"),
      {"cell_size_px", "normal_tolerance_deg", "max_noise_cells", "min_valid_fraction",
       "planarity_sigmas", "depth_jump_ratio", "merge_distance_sigmas", "pixel_distance_sigmas",
       "refine_boundaries", "grow_pixels", "leftover_min_pixels", "fit_interior_pixels",
       "split_creases", "split_rms_sigmas", "split_gain", "noise"});
  perception::PlaneDetectorConfig config = base;
  d.Read("cell_size_px", &config.cell_size_px);
  if (d.Has("normal_tolerance_deg")) {
    config.normal_tolerance_rad = d.Get<double>("normal_tolerance_deg") * kDeg;
  }
  d.Read("max_noise_cells", &config.max_noise_cells);
  d.Read("min_valid_fraction", &config.min_valid_fraction);
  d.Read("planarity_sigmas", &config.planarity_sigmas);
  d.Read("depth_jump_ratio", &config.depth_jump_ratio);
  d.Read("merge_distance_sigmas", &config.merge_distance_sigmas);
  d.Read("pixel_distance_sigmas", &config.pixel_distance_sigmas);
  d.Read("refine_boundaries", &config.refine_boundaries);
  d.Read("grow_pixels", &config.grow_pixels);
  d.Read("leftover_min_pixels", &config.leftover_min_pixels);
  d.Read("fit_interior_pixels", &config.fit_interior_pixels);
  d.Read("split_creases", &config.split_creases);
  d.Read("split_rms_sigmas", &config.split_rms_sigmas);
  d.Read("split_gain", &config.split_gain);
  if (d.Has("noise")) {
    config.noise = ReadNoise(Section(path, "detector.noise", d.Child("noise"),
                                     {"constant_m", "linear", "quadratic_per_m"}));
  }
  try {
    perception::ValidateConfig(config);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
  return config;
}

std::string DetectorConfigToYaml(const perception::PlaneDetectorConfig& c) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "detector" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "cell_size_px" << YAML::Value << c.cell_size_px;
  out << YAML::Key << "normal_tolerance_deg" << YAML::Value << c.normal_tolerance_rad / kDeg;
  out << YAML::Key << "max_noise_cells" << YAML::Value << c.max_noise_cells;
  out << YAML::Key << "min_valid_fraction" << YAML::Value << c.min_valid_fraction;
  out << YAML::Key << "planarity_sigmas" << YAML::Value << c.planarity_sigmas;
  out << YAML::Key << "depth_jump_ratio" << YAML::Value << c.depth_jump_ratio;
  out << YAML::Key << "merge_distance_sigmas" << YAML::Value << c.merge_distance_sigmas;
  out << YAML::Key << "pixel_distance_sigmas" << YAML::Value << c.pixel_distance_sigmas;
  out << YAML::Key << "refine_boundaries" << YAML::Value << c.refine_boundaries;
  out << YAML::Key << "grow_pixels" << YAML::Value << c.grow_pixels;
  out << YAML::Key << "leftover_min_pixels" << YAML::Value << c.leftover_min_pixels;
  out << YAML::Key << "fit_interior_pixels" << YAML::Value << c.fit_interior_pixels;
  out << YAML::Key << "split_creases" << YAML::Value << c.split_creases;
  out << YAML::Key << "split_rms_sigmas" << YAML::Value << c.split_rms_sigmas;
  out << YAML::Key << "split_gain" << YAML::Value << c.split_gain;
  out << YAML::Key << "noise" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "constant_m" << YAML::Value << c.noise.constant_m;
  out << YAML::Key << "linear" << YAML::Value << c.noise.linear;
  out << YAML::Key << "quadratic_per_m" << YAML::Value << c.noise.quadratic_per_m;
  out << YAML::EndMap << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace planegrip::io
