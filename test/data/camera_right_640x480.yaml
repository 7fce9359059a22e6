# The right camera of the test stereo head (see test/ros/target_detector.test), camera_calibration's format.
image_width: 640
image_height: 480
camera_name: test_camera_right
camera_matrix:
  rows: 3
  cols: 3
  data: [605.0, 0.0, 322.0, 0.0, 603.0, 238.0, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.18, 0.04, 0.0, 0.0, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [605.0, 0.0, 322.0, 0.0, 0.0, 603.0, 238.0, 0.0, 0.0, 0.0, 1.0, 0.0]
