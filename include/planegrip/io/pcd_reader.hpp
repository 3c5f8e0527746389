#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "planegrip/sensor/organized_cloud.hpp"

namespace planegrip::io {

/// Reads an organized PCD file (PCL's format, v0.6/0.7): DATA ascii, binary or
/// binary_compressed (LZF), with float (F 4 or F 8) fields x, y and z; other fields are
/// skipped. NaN points are invalid. VIEWPOINT's translation becomes the cloud's viewpoint.
/// Throws InputError naming the file and the problem: wrong magic, missing or inconsistent
/// header fields, unsupported types, HEIGHT 1 (unorganized), absurd dimensions, truncated or
/// corrupt data.
sensor::OrganizedCloud ReadOrganizedPcd(const std::string& path);

/// LZF decompression (the format of PCD binary_compressed). Returns false when the stream is
/// corrupt or does not decompress to exactly `expected_size` bytes.
bool LzfDecompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t expected_size);

}  // namespace planegrip::io
