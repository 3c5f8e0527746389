# A regular heptagonal prism, 20 deg off the robot's axis and 30 mm to the right. No two
# sides are parallel: opposite a side is a corner, and the best pairs lean 12.9 deg off their
# normals, inside the believed cones of 18.4 deg.
name: heptagon_prism
object: {shape: prism, prism: {sides: 7, circumradius_m: 0.13, height_m: 0.15},
         position_m: [0.62, -0.03], yaw_deg: 20, mass_kg: 0.4, friction: 0.6}
robot: {start: {x_m: 0, y_m: 0, yaw_deg: 0}}
seed: 1
