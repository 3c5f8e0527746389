#include "planegrip/io/segcomp_reader.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <regex>

#include "planegrip/core/error.hpp"
#include "planegrip/io/file_bytes.hpp"

namespace planegrip::io {
namespace {

uint32_t BigEndian32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}

}  // namespace

SunRaster ReadSunRaster(const std::string& path) {
  const std::vector<uint8_t> bytes = ReadFileBytes(path);
  constexpr size_t kHeader = 32;
  if (bytes.size() < kHeader) throw InputError(path + ": too short for a Sun rasterfile header");
  uint32_t word[8];
  for (int i = 0; i < 8; ++i) word[i] = BigEndian32(bytes.data() + 4 * i);
  if (word[0] != 0x59a66a95u) throw InputError(path + ": not a Sun rasterfile (bad magic)");
  const uint32_t width = word[1], height = word[2], depth = word[3], type = word[5];
  const uint32_t map_length = word[7];
  if (width < 1 || height < 1 || width > 16384 || height > 16384) {
    throw InputError(path + ": dimensions " + std::to_string(width) + " x " +
                     std::to_string(height) + " are not in 1..16384");
  }
  if (depth != 8) {
    throw InputError(path + ": unsupported depth of " + std::to_string(depth) +
                     " bits (8-bit only)");
  }
  if (type == 2) throw InputError(path + ": RLE-encoded rasterfiles are not supported");
  if (type > 3) throw InputError(path + ": unknown rasterfile type " + std::to_string(type));
  const size_t row_bytes = ((static_cast<size_t>(width) * 8 + 15) / 16) * 2;  // 16-bit rows
  const size_t start = kHeader + static_cast<size_t>(map_length);
  if (map_length > bytes.size() || start + row_bytes * height > bytes.size()) {
    throw InputError(path + ": truncated: " + std::to_string(bytes.size()) + " bytes for a " +
                     std::to_string(width) + " x " + std::to_string(height) + " image");
  }
  SunRaster raster;
  raster.width = static_cast<int>(width);
  raster.height = static_cast<int>(height);
  raster.pixels.resize(static_cast<size_t>(width) * height);
  for (uint32_t r = 0; r < height; ++r) {
    std::copy_n(bytes.data() + start + r * row_bytes, width,
                raster.pixels.data() + static_cast<size_t>(r) * width);
  }
  return raster;
}

SegCompCalibration SegCompCalibrationForImage(int number) {
  SegCompCalibration calibration;
  for (int second : {0, 19, 21, 25, 27, 28, 29}) {
    if (number == second) {
      calibration.offset = 785.410786;
      calibration.scal = 0.773545;
      calibration.f = -1610.981722;
      calibration.c = 1.4508;
    }
  }
  return calibration;
}

int SegCompImageNumber(const std::string& path) {
  static const std::regex kName(R"(abw\.test\.(\d+)\.[A-Za-z-]+)");
  std::smatch match;
  const std::string name = std::filesystem::path(path).filename().string();
  if (!std::regex_match(name, match, kName)) return -1;
  const std::string digits = match[1];
  if (digits.size() > 6) {  // ABW has 40 images; SegComp's sets, at most a few hundred
    throw InputError(path + ": image number " + digits.substr(0, 12) +
                     (digits.size() > 12 ? "..." : "") + " is too large (at most 6 digits)");
  }
  return std::stoi(digits);
}

sensor::OrganizedCloud SegCompRangeToCloud(const SunRaster& range, const SegCompCalibration& cal) {
  sensor::OrganizedCloud cloud;
  cloud.Resize(range.width, range.height);
  const double abs_f = std::abs(cal.f);
  const double center_col = 0.5 * (range.width - 1);  // 255 for the 512-px ABW images
  const double center_row = 0.5 * (range.height - 1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  constexpr double kMm = 1e-3;
  for (int r = 0; r < range.height; ++r) {
    for (int c = 0; c < range.width; ++c) {
      const size_t i = static_cast<size_t>(r) * range.width + c;
      const int v = range.pixels[i];
      if (v == 0) {
        cloud.x[i] = cloud.y[i] = cloud.z[i] = nan;
        continue;
      }
      const double s = v / cal.scal + cal.offset;
      cloud.x[i] = static_cast<float>((c - std::floor(center_col)) * s / abs_f * kMm);
      cloud.y[i] = static_cast<float>((std::floor(center_row) - r) / cal.c * s / abs_f * kMm);
      cloud.z[i] = static_cast<float>((255.0 - v) / cal.scal * kMm);
    }
  }
  cloud.viewpoint_m =
      Eigen::Vector3f(0.0f, 0.0f, static_cast<float>((cal.offset + 255.0 / cal.scal) * kMm));
  return cloud;
}

sensor::OrganizedCloud ReadSegCompRange(const std::string& path) {
  return SegCompRangeToCloud(ReadSunRaster(path),
                             SegCompCalibrationForImage(SegCompImageNumber(path)));
}

}  // namespace planegrip::io
