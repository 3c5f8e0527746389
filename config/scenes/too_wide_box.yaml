# A box 650 mm wide: wider than the hands' 550 mm span, so it must never be gripped.
name: too_wide_box
object: {shape: box, size_m: [0.205, 0.650, 0.150], position_m: [0.80, 0.0], yaw_deg: 0,
         mass_kg: 0.8, friction: 0.6}
robot: {start: {x_m: 0, y_m: 0, yaw_deg: 0}}
seed: 1
