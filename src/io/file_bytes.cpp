#include "planegrip/io/file_bytes.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "planegrip/core/error.hpp"

namespace planegrip::io {

std::vector<uint8_t> ReadFileBytes(const std::string& path, uint64_t max_bytes) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw InputError(path + ": no such file");
  if (std::filesystem::is_directory(status)) throw InputError(path + ": is a directory");
  // Only regular files: a FIFO or a device would block or never end.
  if (!std::filesystem::is_regular_file(status)) throw InputError(path + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open (" + std::strerror(errno) + ")");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path + ": cannot determine the file size");
  if (static_cast<uint64_t>(size) > max_bytes) {
    throw InputError(path + ": file of " + std::to_string(size) + " bytes is larger than the " +
                     std::to_string(max_bytes) + " allowed");
  }
  in.seekg(0, std::ios::beg);
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) {
    throw InputError(path + ": read error");
  }
  return bytes;
}

void WriteFileBytes(const std::string& path, const void* data, size_t size) {
  // Atomically: a temporary file beside it, then a rename, so that a reader (or a run cut
  // short) sees the old file or the new one, never half of one.
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot create (" + std::strerror(errno) + ")");
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.flush();
    if (!out) {
      std::filesystem::remove(temporary);
      throw InputError(path + ": write error");
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary);
    throw InputError(path + ": cannot write (" + ec.message() + ")");
  }
}

void MakeWritableDirectory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw InputError(dir + ": cannot create the output directory" +
                     (ec ? " (" + ec.message() + ")" : std::string(" (not a directory)")));
  }
  // A probe of a few bytes, flushed: a read-only or full file system says so here.
  const std::string probe =
      (std::filesystem::path(dir) / (".planegrip-write-check-" + std::to_string(getpid())))
          .string();
  FILE* f = std::fopen(probe.c_str(), "wb");
  const char bytes[512] = {};
  bool ok = f != nullptr;
  int error = ok ? 0 : errno;
  if (ok && (std::fwrite(bytes, 1, sizeof bytes, f) != sizeof bytes || std::fflush(f) != 0 ||
             fsync(fileno(f)) != 0)) {
    ok = false;
    error = errno;
  }
  if (f != nullptr && std::fclose(f) != 0 && ok) ok = false, error = errno;
  std::remove(probe.c_str());
  if (!ok) {
    throw InputError(dir + ": the output directory is not writable (" + std::strerror(error) + ")");
  }
}

}  // namespace planegrip::io
