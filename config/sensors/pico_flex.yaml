# pmd CamBoard pico flex, the paper's time-of-flight sensor (Section 5.1).
name: pico_flex
camera:
  width_px: 224
  height_px: 171
  horizontal_fov_deg: 60
  vertical_fov_deg: 45
depth_scale_m: 0.001
noise:            # time of flight: about 1 % of the distance
  constant_m: 0.001
  linear: 0.01
  quadratic_per_m: 0.0
