#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "planegrip/sensor/organized_cloud.hpp"

namespace planegrip::io {

/// Reads a 16-bit greyscale PNG depth image (0 = no measurement). Throws InputError naming
/// the file for a missing file, a non-PNG, a truncated or corrupt stream, a bit depth other
/// than 16, colour, or dimensions beyond 16384.
sensor::DepthImage ReadDepthPng(const std::string& path);

/// Writes a 16-bit greyscale PNG (depth images, label images). Throws InputError on failure.
void WriteGray16Png(const std::string& path, int width, int height,
                    const std::vector<uint16_t>& pixels);

/// An 8-bit RGB PNG of width * height * 3 bytes, in memory. Throws InputError on failure.
std::vector<uint8_t> EncodeRgbPng(int width, int height, const std::vector<uint8_t>& rgb);

/// Writes an 8-bit RGB PNG from width * height * 3 bytes. Throws InputError on failure.
void WriteRgbPng(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb);

}  // namespace planegrip::io
