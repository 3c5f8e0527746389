// Every reader against truncated, random and mislabelled files: a clear InputError naming the
// file, never a crash, a hang or another exception.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <functional>
#include <random>

#include "planegrip/core/error.hpp"
#include "planegrip/io/file_bytes.hpp"
#include "planegrip/io/pcd_reader.hpp"
#include "planegrip/io/png_io.hpp"
#include "planegrip/io/segcomp_reader.hpp"
#include "planegrip/io/yaml_config.hpp"
#include "support/errors.hpp"
#include "support/temp_dir.hpp"
#include "support/test_data.hpp"

namespace planegrip::io {
namespace {

using Reader = std::function<void(const std::string&)>;

const std::vector<std::pair<std::string, Reader>>& Readers() {
  static const std::vector<std::pair<std::string, Reader>> readers = {
      {"png", [](const std::string& p) { ReadDepthPng(p); }},
      {"pcd", [](const std::string& p) { ReadOrganizedPcd(p); }},
      {"range", [](const std::string& p) { ReadSegCompRange(p); }},
      {"yaml", [](const std::string& p) { LoadDepthSensorConfig(p); }},
  };
  return readers;
}

// Reads `path`: any failure must be an InputError naming the file; with `must_fail`, a
// successful read is a failure of the test too.
void ExpectCleanOutcome(const Reader& read, const std::string& path, const std::string& what,
                        bool must_fail = false) {
  try {
    read(path);
    if (must_fail) ADD_FAILURE() << what << ": read without an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << what << ": " << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": not an InputError: " << e.what();
  }
}

std::vector<uint8_t> Sample(const std::string& kind, const testing::TempDir& dir) {
  if (kind == "png") {
    WriteGray16Png(dir.File("s.png"), 40, 30, std::vector<uint16_t>(1200, 900));
    return ReadFileBytes(dir.File("s.png"));
  }
  if (kind == "pcd") {
    std::string text =
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
        "WIDTH 4\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 8\nDATA binary\n";
    text.append(8 * 12, '\x01');
    return {text.begin(), text.end()};
  }
  if (kind == "range") {
    std::vector<uint8_t> bytes = {0x59, 0xa6, 0x6a, 0x95, 0, 0, 0, 8, 0, 0, 0, 8, 0, 0, 0, 8,
                                  0,    0,    0,    64,   0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0};
    bytes.resize(32 + 64, 100);
    return bytes;
  }
  const std::string yaml =
      "camera: {width_px: 224, height_px: 171, horizontal_fov_deg: 60, "
      "vertical_fov_deg: 45}\nnoise: {linear: 0.01}\n";
  return {yaml.begin(), yaml.end()};
}

TEST(BadInput, TruncatedFilesGiveAClearError) {
  testing::TempDir dir;
  for (const auto& [kind, read] : Readers()) {
    const std::vector<uint8_t> full = Sample(kind, dir);
    EXPECT_NO_THROW(read(dir.Write("full." + kind, full))) << kind;
    // The sensor YAML's first line is a whole file by itself (the noise takes its defaults):
    // cut at its end, with or without the newline, it reads, as does the whole file without
    // its last newline. Every other cut must not.
    const size_t first_line = std::string(full.begin(), full.end()).find('\n');
    for (size_t length = 0; length < full.size(); length += std::max<size_t>(1, full.size() / 97)) {
      const std::vector<uint8_t> cut(full.begin(), full.begin() + length);
      const bool whole = kind == "yaml" && (length == first_line || length == first_line + 1 ||
                                            length + 1 == full.size());
      ExpectCleanOutcome(read, dir.Write("cut." + kind, cut),
                         kind + " cut at " + std::to_string(length), !whole);
    }
  }
}

TEST(BadInput, RandomAndCorruptedBytesGiveAClearError) {
  testing::TempDir dir;
  std::mt19937 rng(12);
  std::uniform_int_distribution<int> byte(0, 255);
  for (const auto& [kind, read] : Readers()) {
    const std::vector<uint8_t> good = Sample(kind, dir);
    for (int trial = 0; trial < 60; ++trial) {
      std::vector<uint8_t> bytes = good;
      if (trial < 20) {  // pure noise of random length
        bytes.resize(std::uniform_int_distribution<size_t>(0, 4096)(rng));
        for (uint8_t& b : bytes) b = static_cast<uint8_t>(byte(rng));
      } else {  // a few flipped bytes in a good file
        for (int k = 0; k < 1 + trial % 8; ++k) {
          bytes[std::uniform_int_distribution<size_t>(0, bytes.size() - 1)(rng)] =
              static_cast<uint8_t>(byte(rng));
        }
      }
      // Pure noise is never a file (no magic number, no YAML mapping of the right keys); a
      // good file with a few bytes changed may still be one (a PCD's point data, say).
      ExpectCleanOutcome(read, dir.Write("noise." + kind, bytes),
                         kind + " trial " + std::to_string(trial), trial < 20);
    }
  }
}

TEST(BadInput, MislabelledFilesAreRejectedByEveryOtherReader) {
  testing::TempDir dir;
  for (const auto& [kind, read] : Readers()) {
    for (const auto& [other, unused] : Readers()) {
      if (other == kind) continue;
      const std::string path = dir.Write("wrong." + kind, Sample(other, dir));
      try {
        read(path);
        ADD_FAILURE() << "a " << other << " file read as " << kind;
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      }
    }
  }
}

TEST(BadInput, RealFilesCutShortAreRejected) {
  testing::TempDir dir;
  const std::vector<std::pair<std::string, std::string>> files = {
      {"pcd", "kinect-box/box_142255.814212.pcd"},
      {"png", "kinect-box/box_142255.814212_depth_mm.png"},
      {"range", "segcomp-abw/abw.test.1.range"}};
  for (const auto& [kind, relative] : files) {
    PLANEGRIP_REQUIRE_DATA(relative);
    const std::vector<uint8_t> full = ReadFileBytes(testing::DataFile(relative));
    // The PCD ends in about 4 kB of padding, so cuts stay below 99 %.
    for (double fraction : {0.01, 0.3, 0.9, 0.99}) {
      const std::vector<uint8_t> cut(full.begin(), full.begin() + full.size() * fraction);
      const std::string path = dir.Write("real." + kind, cut);
      for (const auto& [reader_kind, read] : Readers()) {
        if (reader_kind != kind) continue;
        EXPECT_THROW(read(path), InputError) << relative << " cut to " << fraction;
      }
    }
  }
}

}  // namespace
}  // namespace planegrip::io

namespace planegrip::io {
namespace {

// Only regular files, and each kind within its size limit: a FIFO would block forever, a
// 50 MB scene took 46 s and 4.9 GB, a 16384 x 16384 PNG ended in std::bad_alloc.
TEST(BadInput, FifosOversizedYamlAndHugeImagesAreRefusedByName) {
  testing::TempDir dir;
  const std::string fifo = dir.File("scene.fifo");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(testing::InputErrorOf([&] { LoadDepthSensorConfig(fifo); }).find("not a regular file"),
            std::string::npos);
  const std::string big =
      dir.Write("big.yaml", "camera: {width_px: 224}\n" + std::string(2 << 20, '#') + "\n");
  EXPECT_NE(testing::InputErrorOf([&] { LoadDepthSensorConfig(big); }).find("larger than the"),
            std::string::npos);
  // 4097 x 4097 zeros: a small file, but one pixel more than 4096 x 4096.
  WriteGray16Png(dir.File("huge.png"), 4097, 4097, std::vector<uint16_t>(4097u * 4097u, 0));
  const std::string message = testing::InputErrorOf([&] { ReadDepthPng(dir.File("huge.png")); });
  EXPECT_NE(message.find("huge.png: 4097 x 4097 pixels is more than"), std::string::npos)
      << message;
}

}  // namespace
}  // namespace planegrip::io

namespace planegrip::io {
namespace {

// An output directory is proved writable before a robot moves: created when missing, and a
// directory no file can be written in (a read-only file system: /proc, whatever the user's
// rights), a path through a file, or a file itself, is an error naming it.
TEST(MakeWritableDirectory, CreatesOrRefusesByName) {
  testing::TempDir dir;
  MakeWritableDirectory(dir.File("new/deeper"));
  EXPECT_TRUE(std::filesystem::is_directory(dir.File("new/deeper")));
  EXPECT_TRUE(std::filesystem::is_empty(dir.File("new/deeper")));  // the probe removed
  dir.Write("file", "x");
  for (const std::string& bad :
       {std::string("/proc/self"), dir.File("file"), dir.File("file/sub")}) {
    try {
      MakeWritableDirectory(bad);
      ADD_FAILURE() << bad << " was taken";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace planegrip::io
