#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "planegrip/sensor/organized_cloud.hpp"

namespace planegrip::io {

/// An 8-bit Sun rasterfile (the SegComp ABW range and ground-truth images).
struct SunRaster {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> pixels;  ///< row-major, row padding removed
};

/// Reads an 8-bit, uncompressed Sun rasterfile. Throws InputError naming the file for a wrong
/// magic number, a depth other than 8 bits, RLE encoding, dimensions outside 1..16384, or
/// truncated data.
SunRaster ReadSunRaster(const std::string& path);

/// The ABW scanner's calibration (../shared/data/README.md).
struct SegCompCalibration {
  double offset = 771.016866;
  double scal = 0.791686;
  double f = -1586.072821;
  double c = 1.4508;
};

/// The calibration of ABW test image `number`: images 0, 19, 21, 25, 27, 28 and 29 use the
/// second calibration, all others the first.
SegCompCalibration SegCompCalibrationForImage(int number);

/// The N of a file named like "abw.test.N.range", or -1; InputError naming the file for an N
/// of more than 6 digits.
int SegCompImageNumber(const std::string& path);

/// Converts an ABW range raster to an organized cloud in the scanner frame, in metres;
/// 0 = no measurement (NaN). The viewpoint is the scanner's centre of projection,
/// (0, 0, OFFSET + 255 / SCAL) mm, so depth from the viewpoint along Z is the range s.
sensor::OrganizedCloud SegCompRangeToCloud(const SunRaster& range,
                                           const SegCompCalibration& calibration);

/// Reads an ABW `.range` file with the calibration its name implies (the first calibration
/// when the name does not follow "abw.test.N.range").
sensor::OrganizedCloud ReadSegCompRange(const std::string& path);

}  // namespace planegrip::io
