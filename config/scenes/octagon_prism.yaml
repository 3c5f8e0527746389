# A regular octagonal prism 7 deg off the robot's axis. Its sides come in parallel pairs, but
# O, P and Q see the front faces and one side, whose partners all face away: the mission
# looks from a further view at the side a partner would face, then grips the parallel pair.
name: octagon_prism
object: {shape: prism, prism: {sides: 8, circumradius_m: 0.13, height_m: 0.15},
         position_m: [0.60, 0.0], yaw_deg: 7, mass_kg: 0.4, friction: 0.6}
robot: {start: {x_m: 0, y_m: 0, yaw_deg: 0}}
seed: 1
