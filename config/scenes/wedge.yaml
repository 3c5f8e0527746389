# A wedge: a box-like polyhedron whose side faces lean 9.9 deg each (front 240 mm wide, back
# 310 mm, 200 mm deep, 150 mm high), so that no two faces are parallel. The hands squeeze it
# across, each pad's push 9.9 deg off its face's normal, inside friction cones of
# atan(0.5 / 1.5) = 18.4 deg (the mission's believed friction and safety factor).
name: wedge
object:
  shape: polyhedron
  vertices_m: [[-0.1, -0.12, 0], [-0.1, 0.12, 0], [0.1, -0.155, 0], [0.1, 0.155, 0],
               [-0.1, -0.12, 0.15], [-0.1, 0.12, 0.15], [0.1, -0.155, 0.15], [0.1, 0.155, 0.15]]
  position_m: [0.57, 0.0]
  yaw_deg: 0
  mass_kg: 0.4
  friction: 0.6
robot: {start: {x_m: 0, y_m: 0, yaw_deg: 0}}
seed: 1
