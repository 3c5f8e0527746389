# A prism with two parallel faces (front and back, as the robot faces it) and two sides
# slanted 14 deg each, 28 deg apart (issue 27): gripped by the slanted pair, inside friction
# cones of 21.8 deg.
name: slanted_prism
object:
  shape: polyhedron
  vertices_m: [[-0.1249, -0.1, 0], [-0.1249, -0.1, 0.15], [0.1249, -0.1, 0], [0.1249, -0.1, 0.15],
               [-0.0751, 0.1, 0], [-0.0751, 0.1, 0.15], [0.0751, 0.1, 0], [0.0751, 0.1, 0.15]]
  position_m: [0.58, 0.0]
  yaw_deg: 90
  mass_kg: 0.4
  friction: 0.6
robot:
  start: {x_m: 0, y_m: 0, yaw_deg: 0}
seed: 1
