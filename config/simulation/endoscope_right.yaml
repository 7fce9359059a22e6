# Right camera of the simulated stereo endoscope (see endoscope_left.yaml); its pose in the left camera frame
# is camera.left_T_right of config/simulation/*.yaml.
image_width: 640
image_height: 480
camera_name: endoscope_right
camera_matrix:
  rows: 3
  cols: 3
  data: [519.2, 0.0, 316.9, 0.0, 518.9, 238.6, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.31, 0.13, -0.0005, 0.0003, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [519.2, 0.0, 316.9, 0.0, 0.0, 518.9, 238.6, 0.0, 0.0, 0.0, 1.0, 0.0]
