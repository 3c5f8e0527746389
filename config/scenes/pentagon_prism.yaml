# A regular pentagonal prism, 7 deg off the robot's axis and 40 mm to the left. No two sides
# are parallel: the best pair meets at 36 deg, a squeeze line 18 deg off each side's normal.
# With the default believed friction (0.5, safety 1.5: cones of 18.4 deg) that leaves 0.4 deg,
# less than the fused normals' error; these pads are rubber on card (friction 0.8), and the
# robot is told 0.6 (cones of 21.8 deg, 3.8 deg to spare).
name: pentagon_prism
object: {shape: prism, prism: {sides: 5, circumradius_m: 0.13, height_m: 0.15},
         position_m: [0.60, 0.04], yaw_deg: 7, mass_kg: 0.4, friction: 0.8}
robot: {start: {x_m: 0, y_m: 0, yaw_deg: 0}}
mission: {believed_friction: 0.6}
seed: 1
