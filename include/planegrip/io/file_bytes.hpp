#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace planegrip::io {

/// Reads a whole file. Throws InputError naming the path when it cannot be opened, is a
/// directory, or is larger than `max_bytes` (default 2 GiB).
std::vector<uint8_t> ReadFileBytes(const std::string& path, uint64_t max_bytes = uint64_t{1} << 31);

/// Writes bytes to a file, replacing it. Throws InputError naming the path on failure.
void WriteFileBytes(const std::string& path, const void* data, size_t size);

/// Creates the directory `dir` (and its parents) and proves it writable by writing and
/// removing a small file in it: called before a robot moves, so that its report can be
/// written. Throws InputError naming `dir` and the cause when it cannot.
void MakeWritableDirectory(const std::string& dir);

}  // namespace planegrip::io
