# simulate_bag profile "kuka" (--profile kuka): a stereo laparoscope on the flange of a KUKA-like arm, as in
# the paper's KUKA LBR iiwa experiment: free 6-DoF viewpoints around the target, so rotations and translations
# are wide. Same keys as ecm.yaml (which documents them); the cartesian robot model's keys are documented here.

seed: 1

robot:
  model: cartesian             # free 6-DoF viewpoints (no kinematic chain: the pose itself is drawn)
  world_frame: ""              # no static parent of the base
  base_frame: iiwa_link_0
  effector_frame: iiwa_link_ee # the flange
  pose_topic: /iiwa/measured_cp  # geometry_msgs/PoseStamped (CRTK-style name; an iiwa driver's topic may differ)
  joint_topic: ""              # the cartesian model has no joints
  world_T_base: {translation: [0.0, 0.0, 0.0], rotation: [0.0, 0.0, 0.0, 1.0]}
  rate_hz: 500.0               # Hz
  # cartesian model: the left camera looks at an aim point near the target centre from
  view_cone_deg: 35.0          # deg; a direction within this angle of the target normal...
  distance_mm: [45.0, 80.0]    # mm; ...at a camera-to-aim distance between these...
  aim_mm: 5.0                  # mm; ...aim point within +-this of the target centre along the target's x and y...
  roll_deg: 90.0               # deg; ...rolled about the line of sight within +-this
  # Kinematic error of the reported flange pose, right-multiplied (Eq. 26 of the paper):
  pose_error: [0.02, 0.05]     # [deg, mm] 1-sigma per axis per pose, blended during moves (KUKA repeatability 0.1 mm)
  pose_jitter: [0.001, 0.003]  # [deg, mm] 1-sigma per axis of white noise per message
  tool_bias: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # constant flange offset [rx, ry, rz deg (rotation vector), tx, ty, tz mm]:
                               # a wrong tool length, which the hand-eye transform absorbs (undetectable)

session:
  poses: 15
  pause_s: 1.0
  move_s: 1.5
  lead_s: 0.5
  start_time_s: 1700000000.0
  min_rotation_deg: 8.0
  min_translation_mm: 15.0
  max_attempts: 20000

camera:
  left_file: config/simulation/endoscope_left.yaml
  right_file: config/simulation/endoscope_right.yaml
  left_frame: laparoscope_left_optical
  right_frame: laparoscope_right_optical
  left_image_topic: /laparoscope/left/image_raw
  left_info_topic: /laparoscope/left/camera_info
  right_image_topic: /laparoscope/right/image_raw
  right_info_topic: /laparoscope/right/camera_info
  left_T_right: {translation: [0.0050, 0.0001, -0.0002], rotation: [0.0017, -0.0087, 0.0003, 0.99996]}
  stereo_tf: true
  stereo_tf_error: [0.02, 0.02]
  images_per_pause: 2
  images_per_move: 1
  rate_hz: 10.0
  latency_s: 0.03
  stamp_offset_s: 0.0
  blur_px: 0.8
  noise: 2.0
  supersample: 3
  margin_px: 12.0
  max_obliquity_deg: 55.0

# The laparoscope's optics 0.3 m along the flange axis.
hand_eye: {translation: [0.0040, -0.0030, 0.3000], rotation: [0.00519, -0.01968, -0.69778, 0.71603]}

target:
  file: config/targets/chessboard_9x6_2.5mm.yaml
  position_mm: [550.0, 0.0, 50.0]  # mm; target centre in the base (cartesian model)
  normal: [0.0, 0.0, -1.0]     # target z (into the board) in the base before tilt and yaw: a board on a table seen from above
  tilt_deg: 10.0
  yaw_deg: 20.0
