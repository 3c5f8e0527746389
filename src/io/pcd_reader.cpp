#include "planegrip/io/pcd_reader.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "planegrip/core/error.hpp"
#include "planegrip/io/file_bytes.hpp"

namespace planegrip::io {
namespace {

constexpr long kMaxSide = 16384;

struct Field {
  std::string name;
  int size = 0;
  char type = 0;
  int count = 1;
  size_t offset = 0;  // within a point record (binary) or token index (ascii)
};

struct Header {
  std::vector<Field> fields;
  long width = -1, height = -1, points = -1;
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();
  std::string data;
  size_t data_offset = 0;
};

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw InputError(path + ": " + what);
}

long ParseLong(const std::string& path, const std::string& key, const std::string& token) {
  try {
    size_t used = 0;
    const long value = std::stol(token, &used);
    if (used != token.size()) throw std::invalid_argument(token);
    return value;
  } catch (const std::exception&) {
    Fail(path, "header field " + key + ": '" + token + "' is not an integer");
  }
}

Header ParseHeader(const std::string& path, const std::vector<uint8_t>& bytes) {
  Header header;
  size_t pos = 0;
  std::vector<std::string> sizes, types, counts;
  bool saw_magic_line = false;
  while (pos < bytes.size() && header.data.empty()) {
    size_t end = pos;
    while (end < bytes.size() && bytes[end] != '\n') ++end;
    std::string line(reinterpret_cast<const char*>(bytes.data()) + pos, end - pos);
    pos = end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') {
      if (line.rfind("# .PCD", 0) == 0) saw_magic_line = true;
      continue;
    }
    std::istringstream tokens(line);
    std::string key;
    tokens >> key;
    std::vector<std::string> values;
    for (std::string v; tokens >> v;) values.push_back(v);
    if (!saw_magic_line && key != "VERSION") {
      Fail(path, "not a PCD file (expected a '# .PCD' or VERSION line first)");
    }
    saw_magic_line = true;
    if (key == "VERSION") {
    } else if (key == "FIELDS") {
      for (const auto& v : values) header.fields.push_back(Field{v});
    } else if (key == "SIZE") {
      sizes = values;
    } else if (key == "TYPE") {
      types = values;
    } else if (key == "COUNT") {
      counts = values;
    } else if (key == "WIDTH" && values.size() == 1) {
      header.width = ParseLong(path, key, values[0]);
    } else if (key == "HEIGHT" && values.size() == 1) {
      header.height = ParseLong(path, key, values[0]);
    } else if (key == "POINTS" && values.size() == 1) {
      header.points = ParseLong(path, key, values[0]);
    } else if (key == "VIEWPOINT" && values.size() == 7) {
      for (int i = 0; i < 3; ++i) header.viewpoint[i] = std::strtof(values[i].c_str(), nullptr);
    } else if (key == "DATA" && values.size() == 1) {
      header.data = values[0];
      header.data_offset = pos;
    } else {
      Fail(path, "unknown or malformed header line '" + line.substr(0, 60) + "'");
    }
  }
  if (header.data.empty()) Fail(path, "no DATA line: not a PCD file or a truncated header");
  if (header.fields.empty()) Fail(path, "header has no FIELDS");
  const size_t n = header.fields.size();
  if (sizes.size() != n || types.size() != n) {
    Fail(path, "SIZE and TYPE must have one entry per field (" + std::to_string(n) + ")");
  }
  if (!counts.empty() && counts.size() != n) Fail(path, "COUNT must have one entry per field");
  size_t offset = 0;
  for (size_t i = 0; i < n; ++i) {
    Field& f = header.fields[i];
    f.size = static_cast<int>(ParseLong(path, "SIZE", sizes[i]));
    if (types[i].size() != 1 || std::string("FIU").find(types[i][0]) == std::string::npos) {
      Fail(path, "field " + f.name + ": unsupported TYPE '" + types[i] + "'");
    }
    f.type = types[i][0];
    f.count = counts.empty() ? 1 : static_cast<int>(ParseLong(path, "COUNT", counts[i]));
    if (f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8) {
      Fail(path, "field " + f.name + ": unsupported SIZE " + sizes[i]);
    }
    if (f.count < 1 || f.count > 4096) Fail(path, "field " + f.name + ": bad COUNT");
    f.offset = offset;
    offset += static_cast<size_t>(f.size) * f.count;
  }
  if (header.width < 1 || header.height < 1 || header.width > kMaxSide ||
      header.height > kMaxSide) {
    Fail(path, "WIDTH and HEIGHT must be in 1..16384, got " + std::to_string(header.width) + " x " +
                   std::to_string(header.height));
  }
  if (header.points < 0) header.points = header.width * header.height;
  if (header.points != header.width * header.height) {
    Fail(path, "POINTS " + std::to_string(header.points) + " is not WIDTH x HEIGHT");
  }
  if (header.height == 1) {
    Fail(path, "the cloud is unorganized (HEIGHT 1); plane detection needs an organized cloud");
  }
  return header;
}

const Field& FindCoordinate(const std::string& path, const Header& header, const char* name) {
  for (const Field& f : header.fields) {
    if (f.name == name) {
      if (f.type != 'F' || (f.size != 4 && f.size != 8) || f.count != 1) {
        Fail(path, std::string("field ") + name + " must be a single F 4 or F 8 value");
      }
      return f;
    }
  }
  Fail(path, std::string("has no field '") + name + "'");
}

float ReadFloat(const uint8_t* p, int size) {
  if (size == 4) {
    float value;
    std::memcpy(&value, p, 4);
    return value;
  }
  double value;
  std::memcpy(&value, p, 8);
  return static_cast<float>(value);
}

}  // namespace

bool LzfDecompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t expected_size) {
  size_t ip = 0, op = 0;
  while (ip < in_size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {  // literal run of ctrl + 1 bytes
      const size_t length = ctrl + 1;
      if (ip + length > in_size || op + length > expected_size) return false;
      std::memcpy(out + op, in + ip, length);
      ip += length;
      op += length;
    } else {  // back reference
      size_t length = ctrl >> 5;
      if (length == 7) {
        if (ip >= in_size) return false;
        length += in[ip++];
      }
      length += 2;
      if (ip >= in_size) return false;
      const size_t distance = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
      if (distance > op || op + length > expected_size) return false;
      for (size_t i = 0; i < length; ++i, ++op) out[op] = out[op - distance];  // may overlap
    }
  }
  return op == expected_size;
}

sensor::OrganizedCloud ReadOrganizedPcd(const std::string& path) {
  const std::vector<uint8_t> bytes = ReadFileBytes(path);
  const Header header = ParseHeader(path, bytes);
  const Field* coordinates[3] = {&FindCoordinate(path, header, "x"),
                                 &FindCoordinate(path, header, "y"),
                                 &FindCoordinate(path, header, "z")};
  sensor::OrganizedCloud cloud;
  cloud.Resize(static_cast<int>(header.width), static_cast<int>(header.height));
  cloud.viewpoint_m = header.viewpoint;
  std::vector<float>* out[3] = {&cloud.x, &cloud.y, &cloud.z};
  const size_t n = cloud.size();
  size_t record = 0;
  for (const Field& f : header.fields) record += static_cast<size_t>(f.size) * f.count;
  const uint8_t* data = bytes.data() + header.data_offset;
  const size_t available = bytes.size() - std::min(bytes.size(), header.data_offset);

  if (header.data == "binary") {
    if (available < n * record) {
      Fail(path, "binary data is truncated: " + std::to_string(available) + " bytes for " +
                     std::to_string(n) + " points of " + std::to_string(record) + " bytes");
    }
    for (int c = 0; c < 3; ++c) {
      for (size_t i = 0; i < n; ++i) {
        (*out[c])[i] = ReadFloat(data + i * record + coordinates[c]->offset, coordinates[c]->size);
      }
    }
  } else if (header.data == "binary_compressed") {
    if (available < 8) Fail(path, "binary_compressed data is truncated (no sizes)");
    uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, data, 4);
    std::memcpy(&uncompressed, data + 4, 4);
    if (uncompressed != n * record) {
      Fail(path, "binary_compressed: uncompressed size " + std::to_string(uncompressed) +
                     " does not match " + std::to_string(n) + " points of " +
                     std::to_string(record) + " bytes");
    }
    if (compressed > available - 8) Fail(path, "binary_compressed data is truncated");
    std::vector<uint8_t> raw(uncompressed);
    if (!LzfDecompress(data + 8, compressed, raw.data(), raw.size())) {
      Fail(path, "binary_compressed data is corrupt (LZF decompression failed)");
    }
    // Decompressed data holds the fields one after another, each for all points.
    for (int c = 0; c < 3; ++c) {
      size_t field_start = 0;
      for (const Field& f : header.fields) {
        if (&f == coordinates[c]) break;
        field_start += n * static_cast<size_t>(f.size) * f.count;
      }
      const int size = coordinates[c]->size;
      for (size_t i = 0; i < n; ++i) {
        (*out[c])[i] = ReadFloat(raw.data() + field_start + i * size, size);
      }
    }
  } else if (header.data == "ascii") {
    const char* p = reinterpret_cast<const char*>(data);
    const char* end = p + available;
    size_t tokens_per_point = 0;
    for (const Field& f : header.fields) tokens_per_point += f.count;
    size_t token_of[3];
    for (int c = 0; c < 3; ++c) {
      token_of[c] = 0;
      for (const Field& f : header.fields) {
        if (&f == coordinates[c]) break;
        token_of[c] += f.count;
      }
    }
    std::string token;
    for (size_t i = 0; i < n; ++i) {
      for (size_t t = 0; t < tokens_per_point; ++t) {
        while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
        if (p >= end) {
          Fail(path, "ascii data is truncated at point " + std::to_string(i) + " of " +
                         std::to_string(n));
        }
        const char* start = p;
        while (p < end && !std::isspace(static_cast<unsigned char>(*p))) ++p;
        for (int c = 0; c < 3; ++c) {
          if (t != token_of[c]) continue;
          token.assign(start, p);
          char* parsed_end = nullptr;
          const float value = std::strtof(token.c_str(), &parsed_end);
          if (parsed_end != token.c_str() + token.size()) {
            Fail(path, "ascii data: '" + token.substr(0, 20) + "' at point " + std::to_string(i) +
                           " is not a number");
          }
          (*out[c])[i] = value;
        }
      }
    }
  } else {
    Fail(path, "unsupported DATA '" + header.data + "' (ascii, binary, binary_compressed)");
  }
  // A point is valid only when all three coordinates are finite.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(cloud.x[i]) || !std::isfinite(cloud.y[i]) || !std::isfinite(cloud.z[i])) {
      cloud.x[i] = cloud.y[i] = cloud.z[i] = nan;
    }
  }
  return cloud;
}

}  // namespace planegrip::io
