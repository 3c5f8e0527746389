# A regular 10-sided prism square to the robot: sides 80 mm wide, 36 deg apart, which at the
# time-of-flight sensor's 1 % noise the detector's small cells merge in pairs unless the
# crease split cuts them apart (docs/plane_detection.md, 3b).
name: decagon_prism
object: {shape: prism, prism: {sides: 10, circumradius_m: 0.13, height_m: 0.15},
         position_m: [0.60, 0.0], yaw_deg: 0, mass_kg: 0.4, friction: 0.6}
robot: {start: {x_m: 0, y_m: 0, yaw_deg: 0}}
seed: 1
