# A 1 kg box whose pads hold at 0.35 while the robot believes 0.6 (issue 27): gripped ahead of
# its centre it pitched in the hands onto an edge and was dragged, called carried; gripped
# through its centre (mission.grip_through_centre) it is carried.
name: low_friction_box
object:
  shape: box
  size_m: [0.205, 0.270, 0.150]
  position_m: [0.5725, 0.0]
  yaw_deg: 0
  mass_kg: 1.0
  friction: 0.35
robot:
  start: {x_m: 0, y_m: 0, yaw_deg: 0}
mission:
  believed_friction: 0.6
  believed_mass_kg: 1.0
seed: 1
