# The Kinect frames of ../shared/data/kinect-box/box_* (PCL test data).
name: kinect_box
camera:
  width_px: 640
  height_px: 480
  fx_px: 525
  fy_px: 525
  cx_px: 320
  cy_px: 240
depth_scale_m: 0.001
noise:            # structured light: about 1.5 mm at 1 m, growing with the square of depth
  constant_m: 0.0005
  linear: 0.0
  quadratic_per_m: 0.0015
