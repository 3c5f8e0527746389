#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "planegrip/perception/plane_detector.hpp"
#include "planegrip/sensor/organized_cloud.hpp"

namespace planegrip::io {

/// The planes as JSON: {"planes": [{"normal", "offset_m", "centroid_m", "pixels", "area_m2",
/// "rms_m", "covariance", "hull_m", "rectangle"}, ...], "status"}, in the cloud's frame.
nlohmann::json PlanesToJson(const perception::PlaneDetection& detection);

/// Writes JSON, pretty-printed. Throws InputError naming the path on failure.
void WriteJson(const std::string& path, const nlohmann::json& json);

/// A distinct colour for label k (k >= 1), stable from run to run.
void LabelColor(int label, uint8_t rgb[3]);

/// The planes coloured over a grey rendering of the depth (like the paper's Fig. 8), RGB.
std::vector<uint8_t> RenderOverlay(const sensor::OrganizedCloud& cloud,
                                   const perception::PlaneDetection& detection);

/// The labelled points, coloured by plane, as binary PLY (x y z float, red green blue uchar,
/// plus an int "plane" property). Throws InputError naming the path on failure.
void WritePlanesPly(const std::string& path, const sensor::OrganizedCloud& cloud,
                    const perception::PlaneDetection& detection);

}  // namespace planegrip::io
