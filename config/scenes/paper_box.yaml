# The paper's layout (Section 4.2, Fig. 4): a light box of 205 x 270 x 150 mm (length along
# X, width, height) centred 572.5 mm in front of the robot, which starts at the origin
# facing +X. Its front face is then at x = 470 mm, from y = -135 to 135 mm.
name: paper_box
object:
  shape: box
  size_m: [0.205, 0.270, 0.150]
  position_m: [0.5725, 0.0]
  yaw_deg: 0
  mass_kg: 0.4
  friction: 0.6
robot:
  start: {x_m: 0, y_m: 0, yaw_deg: 0}
seed: 1
