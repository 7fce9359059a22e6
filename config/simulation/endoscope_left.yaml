# Left camera of the simulated stereo endoscope (simulate_bag, config/simulation/*.yaml), in ROS
# camera_calibration's format: 640 x 480, about 63 deg horizontal field of view, the strong barrel distortion
# of an endoscope, raw (unrectified) images. The target_detector of `make demo` gets the same numbers from
# the bag's camera_info.
image_width: 640
image_height: 480
camera_name: endoscope_left
camera_matrix:
  rows: 3
  cols: 3
  data: [521.3, 0.0, 322.4, 0.0, 520.6, 241.8, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.32, 0.14, 0.0006, -0.0004, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [521.3, 0.0, 322.4, 0.0, 0.0, 520.6, 241.8, 0.0, 0.0, 0.0, 1.0, 0.0]
