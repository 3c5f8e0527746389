# The paper's box turned by 40 deg about its centre. O, P and Q see its 270 mm face towards
# P and its 205 mm face towards Q; a further view finds the first one's partner, a pair
# 205 mm apart the arms cannot grip through its centre, and a second further view the
# second one's: the paper's own pair, turned.
name: turned_box
object: {shape: box, size_m: [0.205, 0.270, 0.150], position_m: [0.5725, 0.0], yaw_deg: 40,
         mass_kg: 0.4, friction: 0.6}
robot: {start: {x_m: 0, y_m: 0, yaw_deg: 0}}
seed: 1
