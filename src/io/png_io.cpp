#include "planegrip/io/png_io.hpp"

#include <png.h>

#include <csetjmp>
#include <cstring>

#include "planegrip/core/error.hpp"
#include "planegrip/io/file_bytes.hpp"

namespace planegrip::io {
namespace {

constexpr uint32_t kMaxSide = 16384;
// At most 2^24 pixels (a 4096 x 4096 frame; a 4K frame is 8.3 M): a depth image's cloud
// takes 12 bytes a pixel more, and 16384 x 16384 ended in std::bad_alloc at 6 GB.
constexpr uint64_t kMaxPixels = uint64_t{1} << 24;

struct MemoryReader {
  const uint8_t* data;
  size_t size;
  size_t offset;
};

void ReadFromMemory(png_structp png, png_bytep out, png_size_t length) {
  auto* reader = static_cast<MemoryReader*>(png_get_io_ptr(png));
  if (reader->offset + length > reader->size) png_error(png, "file is truncated");
  std::memcpy(out, reader->data + reader->offset, length);
  reader->offset += length;
}

// libpng reports errors by longjmp; the message is kept here. Only trivially destructible
// objects live in the frames that setjmp covers.
void OnError(png_structp png, png_const_charp message) {
  auto* buffer = static_cast<char*>(png_get_error_ptr(png));
  std::strncpy(buffer, message, 255);
  buffer[255] = '\0';
  png_longjmp(png, 1);
}
void OnWarning(png_structp, png_const_charp) {}

struct PngHeader {
  uint32_t width = 0, height = 0;
  int bit_depth = 0, color_type = 0, interlace = 0;
};

// Returns false with `error` set on failure. `pixels` is resized by the caller after the
// header is known, through `allocate`.
bool DecodeGray16(const std::vector<uint8_t>& bytes, PngHeader* header,
                  std::vector<uint16_t>* pixels, char* error) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, error, OnError, OnWarning);
  if (png == nullptr) {
    std::strcpy(error, "cannot create a PNG reader");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    std::strcpy(error, "cannot create a PNG reader");
    return false;
  }
  MemoryReader reader{bytes.data(), bytes.size(), 0};
  // volatile: it is set after setjmp, and a local changed between setjmp and longjmp has no
  // defined value after the jump unless it is (without it the rows leaked on a truncated
  // image: found by the PNG fuzzer).
  png_bytep* volatile rows = nullptr;
  if (setjmp(png_jmpbuf(png))) {
    png_free(png, rows);
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_user_limits(png, kMaxSide, kMaxSide);
  png_set_read_fn(png, &reader, ReadFromMemory);
  png_read_info(png, info);
  header->width = png_get_image_width(png, info);
  header->height = png_get_image_height(png, info);
  header->bit_depth = png_get_bit_depth(png, info);
  header->color_type = png_get_color_type(png, info);
  header->interlace = png_get_interlace_type(png, info);
  if (header->bit_depth != 16 || header->color_type != PNG_COLOR_TYPE_GRAY) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::snprintf(error, 256,
                  "unsupported PNG: bit depth %d, colour type %d; a depth image must be "
                  "16-bit greyscale",
                  header->bit_depth, header->color_type);
    return false;
  }
  if (static_cast<uint64_t>(header->width) * header->height > kMaxPixels) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::snprintf(error, 256, "%u x %u pixels is more than a depth image may have (%llu)",
                  header->width, header->height, static_cast<unsigned long long>(kMaxPixels));
    return false;
  }
  png_set_swap(png);  // PNG stores 16-bit samples big-endian
  if (header->interlace != PNG_INTERLACE_NONE) png_set_interlace_handling(png);
  png_read_update_info(png, info);
  pixels->resize(static_cast<size_t>(header->width) * header->height);
  rows = static_cast<png_bytep*>(png_malloc(png, sizeof(png_bytep) * header->height));
  for (uint32_t v = 0; v < header->height; ++v) {
    rows[v] = reinterpret_cast<png_bytep>(pixels->data() + static_cast<size_t>(v) * header->width);
  }
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  png_free(png, rows);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

struct MemoryWriter {
  std::vector<uint8_t>* out;
};
void WriteToMemory(png_structp png, png_bytep data, png_size_t length) {
  auto* writer = static_cast<MemoryWriter*>(png_get_io_ptr(png));
  writer->out->insert(writer->out->end(), data, data + length);
}
void FlushMemory(png_structp) {}

bool Encode(int width, int height, int bit_depth, int color_type, const uint8_t* data,
            size_t row_bytes, std::vector<uint8_t>* out, char* error) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, error, OnError, OnWarning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  MemoryWriter writer{out};
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &writer, WriteToMemory, FlushMemory);
  png_set_IHDR(png, info, width, height, bit_depth, color_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 3);
  png_write_info(png, info);
  if (bit_depth == 16) png_set_swap(png);
  for (int v = 0; v < height; ++v) {
    png_write_row(png, const_cast<png_bytep>(data + static_cast<size_t>(v) * row_bytes));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

void CheckSize(const std::string& path, int width, int height, size_t have, size_t per_pixel) {
  if (width <= 0 || height <= 0 || width > static_cast<int>(kMaxSide) ||
      height > static_cast<int>(kMaxSide)) {
    throw InputError(path + ": cannot write an image of " + std::to_string(width) + " x " +
                     std::to_string(height));
  }
  if (have != static_cast<size_t>(width) * height * per_pixel) {
    throw InputError(path + ": pixel buffer does not match the image size");
  }
}

}  // namespace

sensor::DepthImage ReadDepthPng(const std::string& path) {
  const std::vector<uint8_t> bytes = ReadFileBytes(path);
  if (bytes.size() < 8 || png_sig_cmp(bytes.data(), 0, 8) != 0) {
    throw InputError(path + ": not a PNG file (bad signature)");
  }
  sensor::DepthImage image;
  PngHeader header;
  char error[256] = {0};
  if (!DecodeGray16(bytes, &header, &image.data, error)) {
    throw InputError(path + ": " + error);
  }
  image.width = static_cast<int>(header.width);
  image.height = static_cast<int>(header.height);
  return image;
}

void WriteGray16Png(const std::string& path, int width, int height,
                    const std::vector<uint16_t>& pixels) {
  CheckSize(path, width, height, pixels.size(), 1);
  std::vector<uint8_t> encoded;
  char error[256] = {0};
  if (!Encode(width, height, 16, PNG_COLOR_TYPE_GRAY,
              reinterpret_cast<const uint8_t*>(pixels.data()), sizeof(uint16_t) * width, &encoded,
              error)) {
    throw InputError(path + ": cannot encode PNG: " + error);
  }
  WriteFileBytes(path, encoded.data(), encoded.size());
}

std::vector<uint8_t> EncodeRgbPng(int width, int height, const std::vector<uint8_t>& rgb) {
  CheckSize("RGB image", width, height, rgb.size(), 3);
  std::vector<uint8_t> encoded;
  char error[256] = {0};
  if (!Encode(width, height, 8, PNG_COLOR_TYPE_RGB, rgb.data(), 3 * static_cast<size_t>(width),
              &encoded, error)) {
    throw InputError(std::string("cannot encode PNG: ") + error);
  }
  return encoded;
}

void WriteRgbPng(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb) {
  CheckSize(path, width, height, rgb.size(), 3);
  const std::vector<uint8_t> encoded = EncodeRgbPng(width, height, rgb);
  WriteFileBytes(path, encoded.data(), encoded.size());
}

}  // namespace planegrip::io
