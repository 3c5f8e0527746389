# A regular triangular prism, 10 deg off the robot's axis and 50 mm to the left: any two of
# its sides meet at 60 deg, so a squeeze line between them leans 30 deg off each side's
# normal, outside friction cones of atan(0.5 / 1.5) = 18.4 deg (the mission's believed
# friction and safety factor). It cannot be held, and the mission ends in no_grippable_pair
# (after looking from further views for a partner side that is not there).
name: triangle_prism
object: {shape: prism, prism: {sides: 3, circumradius_m: 0.13, height_m: 0.15},
         position_m: [0.60, 0.05], yaw_deg: 10, mass_kg: 0.4, friction: 0.6}
robot: {start: {x_m: 0, y_m: 0, yaw_deg: 0}}
seed: 1
