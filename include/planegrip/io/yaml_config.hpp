#pragma once

#include <string>

#include "planegrip/perception/plane_detector.hpp"
#include "planegrip/sensor/camera_model.hpp"

namespace planegrip::io {

/// Reads a depth sensor file:
///   camera: {width_px, height_px, and either fx_px, fy_px, cx_px, cy_px or
///            horizontal_fov_deg, vertical_fov_deg}
///   depth_scale_m: 0.001            (optional)
///   noise: {constant_m, linear, quadratic_per_m}   (optional)
/// Throws InputError naming the file and the key for a missing, unknown or bad value.
sensor::DepthSensorConfig LoadDepthSensorConfig(const std::string& path);

/// Reads a detector file: a top-level `detector:` map whose keys are the fields of
/// PlaneDetectorConfig (angles in degrees: normal_tolerance_deg), any subset, over `base`.
/// Throws InputError naming the file and key for unknown keys and bad values.
perception::PlaneDetectorConfig LoadDetectorConfig(
    const std::string& path, const perception::PlaneDetectorConfig& base = {});

/// The detector config as YAML, in the form LoadDetectorConfig reads.
std::string DetectorConfigToYaml(const perception::PlaneDetectorConfig& config);

}  // namespace planegrip::io
