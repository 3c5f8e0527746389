# An irregular convex polyhedron: a six-sided prism, 140 mm high, whose sides have no parallel
# pair. The three nearest to opposite pairs meet at 6.4, 11.8 and 13.7 deg (squeeze lines
# 3.2 to 6.9 deg off the normals, inside the believed cones of 18.4 deg).
name: irregular_prism
object:
  shape: polyhedron
  vertices_m: [[0.073, 0.088, 0], [-0.082, 0.109, 0], [-0.133, 0.025, 0], [-0.114, -0.074, 0],
               [0.031, -0.11, 0], [0.12, -0.022, 0],
               [0.073, 0.088, 0.14], [-0.082, 0.109, 0.14], [-0.133, 0.025, 0.14],
               [-0.114, -0.074, 0.14], [0.031, -0.11, 0.14], [0.12, -0.022, 0.14]]
  position_m: [0.60, 0.0]
  yaw_deg: 15
  mass_kg: 0.4
  friction: 0.6
robot: {start: {x_m: 0, y_m: 0, yaw_deg: 0}}
seed: 1
