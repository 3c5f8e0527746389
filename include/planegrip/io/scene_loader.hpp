#pragma once

#include <string>

#include "planegrip/sim/scene.hpp"

namespace planegrip::io {

/// Reads a scene file (docs/scenes.md):
///   object: {shape: box | prism | polyhedron, size_m: [l, w, h] (box),
///            prism: {sides, circumradius_m, height_m}, vertices_m: [[x, y, z], ...]
///            (polyhedron), position_m: [x, y], yaw_deg, mass_kg, friction}
///   robot: {start: {x_m, y_m, yaw_deg}}
///   seed: 1
/// Every key but object.shape has a default. Unknown keys, wrong types, non-positive sizes,
/// a prism of fewer than 3 sides, a polyhedron of fewer than 4 points or with z < 0, are
/// errors naming the file and key.
sim::Scene LoadScene(const std::string& path);

}  // namespace planegrip::io
