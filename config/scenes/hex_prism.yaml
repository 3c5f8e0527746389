# A regular hexagonal prism with a vertex towards the robot: the faces to its left and right
# (normals +-Y, 225 mm apart) are a parallel pair that P and Q see. (With a flat face towards
# the robot, O, P and Q see that face and its two neighbours, whose parallel partners all face
# away: the mission then ends in no_grippable_pair.)
name: hex_prism
object: {shape: prism, prism: {sides: 6, circumradius_m: 0.13, height_m: 0.15},
         position_m: [0.60, 0.0], yaw_deg: 0, mass_kg: 0.4, friction: 0.6}
robot: {start: {x_m: 0, y_m: 0, yaw_deg: 0}}
seed: 1
