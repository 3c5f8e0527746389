# The paper's box 100 mm to the left of the robot's centre line.
name: offset_box
object: {shape: box, size_m: [0.205, 0.270, 0.150], position_m: [0.5725, 0.10], yaw_deg: 0,
         mass_kg: 0.4, friction: 0.6}
robot: {start: {x_m: 0, y_m: 0, yaw_deg: 0}}
seed: 1
