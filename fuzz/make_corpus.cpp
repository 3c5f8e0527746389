// Writes the fuzzers' seed corpus: for each reader a few small valid files (and the shipped
// configuration files), from which libFuzzer mutates. Run by scripts/run-fuzzer.sh:
//   make_corpus SOURCE_DIR OUT_DIR
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "planegrip/io/file_bytes.hpp"
#include "planegrip/io/plane_writers.hpp"
#include "planegrip/io/png_io.hpp"
#include "planegrip/io/trial_io.hpp"

namespace fs = std::filesystem;
using namespace planegrip;

namespace {

void Write(const fs::path& path, const std::string& text) {
  io::WriteFileBytes(path.string(), text.data(), text.size());
}

void Write(const fs::path& path, const std::vector<uint8_t>& bytes) {
  io::WriteFileBytes(path.string(), bytes.data(), bytes.size());
}

// A Sun raster of 8 x 8 bytes: the layout of SegComp's .range and .gt-seg files.
std::vector<uint8_t> SunRaster(uint8_t value) {
  std::vector<uint8_t> bytes = {0x59, 0xa6, 0x6a, 0x95, 0, 0, 0, 8, 0, 0, 0, 8, 0, 0, 0, 8,
                                0,    0,    0,    64,   0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0};
  bytes.resize(32 + 64, value);
  return bytes;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_corpus SOURCE_DIR OUT_DIR\n");
    return 2;
  }
  const fs::path source = argv[1], out = argv[2];
  for (const char* reader : {"png", "pcd", "segcomp_range", "segcomp_truth", "scene", "sensor",
                             "urdf", "planes_json", "runs_csv", "frame_decoder", "http_request"}) {
    fs::create_directories(out / reader);
  }
  std::vector<uint16_t> depth(8 * 6);
  for (size_t i = 0; i < depth.size(); ++i) depth[i] = static_cast<uint16_t>(i % 7 ? 900 + i : 0);
  io::WriteGray16Png((out / "png/depth.png").string(), 8, 6, depth);

  std::string pcd =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
      "WIDTH 4\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 8\nDATA binary\n";
  pcd.append(8 * 12, '\x01');
  Write(out / "pcd/binary.pcd", pcd);
  Write(out / "pcd/ascii.pcd",
        "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
        "WIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n"
        "0 0 1 0\n0.1 0 1 0\nnan nan nan 0\n0.1 0.1 1.1 0\n");

  Write(out / "segcomp_range/abw.test.7.range", SunRaster(100));
  Write(out / "segcomp_truth/abw.test.7.gt-seg", SunRaster(10));

  for (const char* dir : {"scenes", "sensors"}) {
    for (const auto& entry : fs::directory_iterator(source / "config" / dir)) {
      fs::copy_file(
          entry.path(),
          out / (dir == std::string("scenes") ? "scene" : "sensor") / entry.path().filename(),
          fs::copy_options::overwrite_existing);
    }
  }
  fs::copy_file(source / "config/robot/planegrip_quadruped.urdf", out / "urdf/robot.urdf",
                fs::copy_options::overwrite_existing);

  nlohmann::json plane = {{"normal", {0, 0, -1}},
                          {"offset_m", 1.0},
                          {"centroid_m", {0, 0, 1}},
                          {"area_m2", 0.01},
                          {"pixels", 100},
                          {"rms_m", 0.001},
                          {"hull_m", {{-0.05, -0.05, 1}, {0.05, -0.05, 1}, {0.05, 0.05, 1}}}};
  io::WriteJson((out / "planes_json/planes.json").string(), {{"planes", {plane, plane}}});

  mission::TrialRecord carried;
  carried.run = 0, carried.seed = 11, carried.terminal_state = "carried", carried.success = true;
  carried.reached_grip_pose = true;
  mission::TrialRecord failed = carried;
  failed.run = 2, failed.terminal_state = "no_contact", failed.success = false;
  io::WriteRunsCsv((out / "runs_csv/runs.csv").string(), {carried, failed});
  // The console's requests as the page and scripts send them.
  Write(out / "http_request/get.txt",
        std::string("GET /api/events?poll=1&run=2&since=5&token=abc HTTP/1.1\r\nHost: "
                    "127.0.0.1:8080\r\nCookie: a=1; planegrip_token=abc\r\n\r\n"));
  Write(out / "http_request/post.txt",
        std::string("POST /api/drive HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer "
                    "abc\r\nContent-Type: application/json\r\nContent-Length: 17\r\n\r\n"
                    "{\"forward_m\":0.1}GET / HTTP/1.0\n\n"));
  std::printf("make_corpus: seeds in %s\n", out.c_str());
  return 0;
}
