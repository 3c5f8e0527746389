# A box 500 mm wide, near the hands' 550 mm span.
name: wide_box
object: {shape: box, size_m: [0.205, 0.500, 0.150], position_m: [0.70, 0.0], yaw_deg: 0,
         mass_kg: 0.6, friction: 0.6}
robot: {start: {x_m: 0, y_m: 0, yaw_deg: 0}}
seed: 1
