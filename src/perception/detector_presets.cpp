#include "planegrip/core/error.hpp"
#include "planegrip/perception/plane_detector.hpp"

namespace planegrip::perception {

PlaneDetectorConfig DetectorPreset(const std::string& name) {
  PlaneDetectorConfig config;  // the paper's cells, tolerance and noise filter
  if (name == "paper") {
    config.noise.constant_m = 0.001;
    config.noise.linear = 0.01;
    config.noise.quadratic_per_m = 0.0;
    // At 1 % noise the 5-px cells' normals cannot keep faces 36 deg apart (a decagon's).
    config.split_creases = true;
  } else if (name == "kinect") {
    config.cell_size_px = 10;
    config.noise.constant_m = 0.0005;
    config.noise.linear = 0.0;
    config.noise.quadratic_per_m = 0.0015;
  } else if (name == "segcomp-abw") {
    // Tuned on the ten ABW images in ../shared/data (docs/BENCHMARK.md): 7-px cells are
    // about 4 x 3 mm there, against a depth quantisation of 1.26 mm. Cells that agree within
    // 25 deg merge only when their planes also meet within the noise; pixels join a plane
    // within 2.5 sigma of it.
    config.cell_size_px = 7;
    config.normal_tolerance_rad = 25.0 * M_PI / 180.0;
    config.max_noise_cells = 6;
    config.pixel_distance_sigmas = 2.5;
    config.min_valid_fraction = 0.6;
    config.noise.constant_m = 0.0006;
    config.noise.linear = 0.0;
    config.noise.quadratic_per_m = 0.0;
    // Thin faces and creases, which the cells miss, pixel by pixel.
    config.grow_pixels = true;
    config.leftover_min_pixels = 75;
    // Plane parameters from the pixels off each plane's edge.
    config.fit_interior_pixels = true;
  } else {
    throw InputError("unknown detector preset '" + name + "' (paper, kinect, segcomp-abw)");
  }
  return config;
}

std::vector<std::string> DetectorPresetNames() { return {"paper", "kinect", "segcomp-abw"}; }

}  // namespace planegrip::perception
