#include "planegrip/io/plane_writers.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

#include "planegrip/core/error.hpp"
#include "planegrip/io/file_bytes.hpp"

namespace planegrip::io {
namespace {

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::json Vec(const Eigen::Vector2d& v) { return {v.x(), v.y()}; }

}  // namespace

nlohmann::json PlanesToJson(const perception::PlaneDetection& detection) {
  nlohmann::json planes = nlohmann::json::array();
  for (size_t k = 0; k < detection.planes.size(); ++k) {
    const perception::DetectedPlane& p = detection.planes[k];
    nlohmann::json hull = nlohmann::json::array();
    const Eigen::Vector3d* h = perception::HullBegin(detection, p);
    for (int i = 0; i < p.hull_size; ++i) hull.push_back(Vec(h[i]));
    nlohmann::json covariance = nlohmann::json::array();
    for (int r = 0; r < 4; ++r) {
      covariance.push_back(
          {p.covariance(r, 0), p.covariance(r, 1), p.covariance(r, 2), p.covariance(r, 3)});
    }
    const Eigen::Vector3d rect_center =
        p.centroid_m + p.extent.center.x() * p.axis_u + p.extent.center.y() * p.axis_v;
    const Eigen::Vector3d rect_axis =
        (p.extent.axis.x() * p.axis_u + p.extent.axis.y() * p.axis_v).normalized();
    planes.push_back({
        {"label", k + 1},
        {"normal", Vec(p.plane.normal)},
        {"offset_m", p.plane.offset_m},
        {"centroid_m", Vec(p.centroid_m)},
        {"pixels", p.pixels},
        {"cells", p.cells},
        {"area_m2", p.area_m2},
        {"rms_m", p.rms_m},
        {"covariance", covariance},
        {"hull_m", hull},
        {"rectangle",
         {{"center_m", Vec(rect_center)},
          {"axis", Vec(rect_axis)},
          {"size_m", Vec(p.extent.size)}}},
    });
  }
  return {{"status", perception::to_string(detection.status)},
          {"width", detection.width},
          {"height", detection.height},
          {"planes", planes}};
}

void WriteJson(const std::string& path, const nlohmann::json& json) {
  const std::string text = json.dump(2) + "\n";
  WriteFileBytes(path, text.data(), text.size());
}

void LabelColor(int label, uint8_t rgb[3]) {
  // Hues spaced by the golden angle, alternating brightness: neighbours in the list differ.
  const double hue = std::fmod(label * 137.508, 360.0) / 60.0;
  const double value = label % 2 == 0 ? 0.85 : 1.0, saturation = 0.75;
  const double c = value * saturation;
  const double x = c * (1.0 - std::abs(std::fmod(hue, 2.0) - 1.0));
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(hue)) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  const double m = value - c;
  rgb[0] = static_cast<uint8_t>(std::lround(255 * (r + m)));
  rgb[1] = static_cast<uint8_t>(std::lround(255 * (g + m)));
  rgb[2] = static_cast<uint8_t>(std::lround(255 * (b + m)));
}

std::vector<uint8_t> RenderOverlay(const sensor::OrganizedCloud& cloud,
                                   const perception::PlaneDetection& detection) {
  const size_t n = cloud.size();
  std::vector<uint8_t> rgb(3 * n, 0);
  // Grey: near is bright, far is dark, over the valid depth range.
  const float vz = cloud.viewpoint_m.z();
  float near = std::numeric_limits<float>::infinity(), far = -near;
  for (size_t i = 0; i < n; ++i) {
    if (!cloud.IsValid(i)) continue;
    const float d = std::abs(cloud.z[i] - vz);
    near = std::min(near, d), far = std::max(far, d);
  }
  const float span = far > near ? far - near : 1.0f;
  const bool labelled = detection.labels.size() == n;
  for (size_t i = 0; i < n; ++i) {
    uint8_t* out = &rgb[3 * i];
    if (!cloud.IsValid(i)) continue;  // black: no measurement
    const float grey = 230.0f - 180.0f * (std::abs(cloud.z[i] - vz) - near) / span;
    const int label = labelled ? detection.labels[i] : 0;
    if (label == 0) {
      out[0] = out[1] = out[2] = static_cast<uint8_t>(grey);
      continue;
    }
    uint8_t color[3];
    LabelColor(label, color);
    // Plane boundaries darker, so neighbouring planes of similar colour stay apart.
    const size_t u = i % cloud.width, v = i / cloud.width;
    const bool edge =
        (u + 1 < static_cast<size_t>(cloud.width) && detection.labels[i + 1] != label) ||
        (v + 1 < static_cast<size_t>(cloud.height) && detection.labels[i + cloud.width] != label);
    const float shade = edge ? 0.45f : (0.55f + 0.45f * grey / 230.0f);
    for (int ch = 0; ch < 3; ++ch) out[ch] = static_cast<uint8_t>(color[ch] * shade);
  }
  return rgb;
}

void WritePlanesPly(const std::string& path, const sensor::OrganizedCloud& cloud,
                    const perception::PlaneDetection& detection) {
  const size_t n = cloud.size();
  if (detection.labels.size() != n) throw InputError(path + ": labels do not match the cloud");
  size_t count = 0;
  for (size_t i = 0; i < n; ++i) count += detection.labels[i] > 0;
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment planegrip planes\n";
  out += "element vertex " + std::to_string(count) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out += "property int plane\nend_header\n";
  const size_t header = out.size();
  constexpr size_t kRecord = 3 * sizeof(float) + 3 + sizeof(int32_t);
  out.resize(header + count * kRecord);
  char* p = out.data() + header;
  for (size_t i = 0; i < n; ++i) {
    const int label = detection.labels[i];
    if (label == 0) continue;
    const float xyz[3] = {cloud.x[i], cloud.y[i], cloud.z[i]};
    uint8_t color[3];
    LabelColor(label, color);
    const int32_t plane = label;
    std::memcpy(p, xyz, sizeof(xyz));
    std::memcpy(p + 12, color, 3);
    std::memcpy(p + 15, &plane, 4);
    p += kRecord;
  }
  WriteFileBytes(path, out.data(), out.size());
}

}  // namespace planegrip::io
