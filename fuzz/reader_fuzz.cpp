// libFuzzer target for one of planegrip's file readers, chosen at compile time by
// PLANEGRIP_FUZZ_READER (fuzz/CMakeLists.txt builds one binary per reader). Whatever bytes the
// file holds, the reader must return or throw planegrip::InputError naming the file: any
// other exception, a crash, a sanitizer report, a leak or a hang is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "planegrip/core/error.hpp"
#include "planegrip/io/pcd_reader.hpp"
#include "planegrip/io/plan_writers.hpp"
#include "planegrip/io/png_io.hpp"
#include "planegrip/io/robot_loader.hpp"
#include "planegrip/io/scene_loader.hpp"
#include "planegrip/io/segcomp_reader.hpp"
#include "planegrip/io/trial_io.hpp"
#include "planegrip/io/yaml_config.hpp"

namespace {

using namespace planegrip;

#define PLANEGRIP_STR2(x) #x
#define PLANEGRIP_STR(x) PLANEGRIP_STR2(x)
constexpr const char* kReader = PLANEGRIP_STR(PLANEGRIP_FUZZ_READER);

// The file name each reader expects (the SegComp readers take the image number from it).
const char* Extension(const std::string& reader) {
  if (reader == "png") return "png";
  if (reader == "pcd") return "pcd";
  if (reader == "segcomp_range") return "range";
  if (reader == "segcomp_truth") return "gt-seg";
  if (reader == "urdf") return "urdf";
  if (reader == "planes_json") return "json";
  if (reader == "runs_csv") return "csv";
  return "yaml";  // scene, sensor
}

void Read(const std::string& reader, const std::string& path) {
  if (reader == "png") {
    io::ReadDepthPng(path);
  } else if (reader == "pcd") {
    io::ReadOrganizedPcd(path);
  } else if (reader == "segcomp_range") {
    io::ReadSegCompRange(path);
  } else if (reader == "segcomp_truth") {
    io::ReadSunRaster(path);
  } else if (reader == "scene") {
    io::LoadSceneSettings(path);
  } else if (reader == "sensor") {
    io::LoadDepthSensorConfig(path);
  } else if (reader == "urdf") {
    io::LoadRobotModel(path);
  } else if (reader == "planes_json") {
    io::ReadPlanesJson(path);
  } else if (reader == "runs_csv") {
    io::ReadRunsCsv(path);
  } else {
    std::fprintf(stderr, "reader_fuzz: unknown reader '%s'\n", reader.c_str());
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // One file per process, rewritten for each input (the readers read files, and only
  // regular ones).
  static const std::string path =
      "/tmp/planegrip-fuzz-" + std::to_string(getpid()) + "/abw.test.7." + Extension(kReader);
  static const bool made = [] {
    const std::string dir = path.substr(0, path.rfind('/'));
    return std::system(("mkdir -p " + dir).c_str()) == 0;
  }();
  if (!made) std::abort();
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, file) != size) std::abort();
  std::fclose(file);
  try {
    Read(kReader, path);
  } catch (const InputError& e) {
    if (std::string(e.what()).find(path) == std::string::npos &&
        std::string(e.what()).find("abw.test.7") == std::string::npos) {
      std::fprintf(stderr, "reader_fuzz: an error that does not name the file: %s\n", e.what());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "reader_fuzz: not an InputError: %s\n", e.what());
    std::abort();
  }
  return 0;
}
