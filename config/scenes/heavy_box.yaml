# An 8 kg box, the robot told its mass (issue 27): the squeeze planned for it holds, the servos
# sag at their effort limits and the hands rise 20 mm of 60: too_heavy, set down.
name: heavy_box
object:
  shape: box
  size_m: [0.205, 0.270, 0.150]
  position_m: [0.5725, 0.0]
  yaw_deg: 0
  mass_kg: 8.0
  friction: 0.6
robot:
  start: {x_m: 0, y_m: 0, yaw_deg: 0}
mission:
  believed_mass_kg: 8.0
seed: 1
