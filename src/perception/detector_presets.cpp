#include "planegrip/core/error.hpp"
#include "planegrip/perception/plane_detector.hpp"

namespace planegrip::perception {

PlaneDetectorConfig DetectorPreset(const std::string& name) {
  PlaneDetectorConfig config;  // the paper's cells, tolerance and noise filter
  if (name == "paper") {
    config.noise.constant_m = 0.001;
    config.noise.linear = 0.01;
    config.noise.quadratic_per_m = 0.0;
  } else if (name == "kinect") {
    config.cell_size_px = 10;
    config.noise.constant_m = 0.0005;
    config.noise.linear = 0.0;
    config.noise.quadratic_per_m = 0.0015;
  } else if (name == "segcomp-abw") {
    // Tuned on the ten ABW images in ../shared/data (docs/BENCHMARK.md): 8-px cells are
    // about 5 x 3.5 mm there, against a depth quantisation of 1.26 mm.
    config.cell_size_px = 8;
    config.normal_tolerance_rad = 15.0 * M_PI / 180.0;
    config.max_noise_cells = 5;
    config.noise.constant_m = 0.0006;
    config.noise.linear = 0.0;
    config.noise.quadratic_per_m = 0.0;
    // Thin faces and creases, which the cells miss, pixel by pixel.
    config.grow_pixels = true;
    config.leftover_min_pixels = 75;
  } else {
    throw InputError("unknown detector preset '" + name + "' (paper, kinect, segcomp-abw)");
  }
  return config;
}

std::vector<std::string> DetectorPresetNames() { return {"paper", "kinect", "segcomp-abw"}; }

}  // namespace planegrip::perception
