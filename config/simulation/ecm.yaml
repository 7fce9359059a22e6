# simulate_bag profile "ecm" (the default): a stereo endoscope held by a da Vinci ECM-like arm, as in the
# paper's da Vinci experiment: motion pivots about the remote centre of motion (RCM), so rotations and
# translations are small. Every key is optional in a file given with --config (missing keys take the value
# shown here); --set KEY=VALUE overrides one (dotted keys: --set robot.yaw_deg=12). Units are in the key names.
# Paths are relative to the handeye_ata package directory unless absolute.

seed: 1                        # random seed of poses, noise and images (the same seed gives the same bag)

robot:
  model: ecm                   # ecm: RCM chain (yaw, pitch, insertion, roll) | cartesian: free 6-DoF poses (kuka.yaml)
  # dVRK 2.x names: TF world_frame -> base_frame (static) -> effector_frame, and the arm's CRTK topics.
  world_frame: Cart            # parent of base_frame (the set-up joints' cart); "" = no such static TF
  base_frame: ECM_base         # the arm's base frame; for the ecm model its origin is the RCM
  effector_frame: ECM          # the endoscope tip frame (z along the shaft, out of the tip)
  pose_topic: /ECM/measured_cp # geometry_msgs/PoseStamped, pose of effector_frame in base_frame (dVRK 2.2+)
  joint_topic: /ECM/measured_js  # sensor_msgs/JointState (outer_yaw, outer_pitch, insertion, outer_roll; rad, m); "" = none
  world_T_base: {translation: [0.0, 0.35, 0.60], rotation: [1.0, 0.0, 0.0, 0.0]}  # static TF world -> base (m, [qx, qy, qz, qw])
  rate_hz: 200.0               # Hz; TF, measured_cp and measured_js rate (the dVRK publishes at 100-1000 Hz)
  # ecm model: the chain base_T_effector = Rx(yaw) Ry(pitch) Tz(insertion) Rz(roll), base z along the shaft at
  # zero yaw and pitch (an ECM-like RCM chain, not the dVRK's DH parameters). Poses are drawn uniformly in:
  yaw_deg: 10.0                # deg; yaw within +-this
  pitch_deg: 10.0              # deg; pitch within +-this
  insertion_mm: [50.0, 75.0]   # mm; insertion (RCM to tip) between these
  roll_deg: 45.0               # deg; roll about the shaft within +-this
  # Kinematic error of the reported pose (what the calibration has to live with; cable stretch on a da Vinci):
  joint_error: [0.05, 0.05, 0.1, 0.1]    # 1-sigma per pose of [yaw deg, pitch deg, insertion mm, roll deg], drawn at
                                         # each pose and blended during moves (smooth in time)
  joint_jitter: [0.002, 0.002, 0.005, 0.004]  # 1-sigma of white noise per message, same units (encoder jitter)
  joint_bias: [0.0, 0.0, 0.0, 0.0]       # constant offset of the reported joints, same units (e.g. a mis-homed insertion)
  # cartesian model only (documented in kuka.yaml): view_cone_deg, distance_mm, aim_mm, pose_error, pose_jitter, tool_bias

session:
  poses: 15                    # pauses (each one a sample in auto mode)
  pause_s: 1.0                 # s; the operator holds the arm still this long at each pose
  move_s: 1.2                  # s; smooth (cosine) joint-space move between poses
  lead_s: 0.5                  # s; robot data before the first pose and after the last
  start_time_s: 1700000000.0   # s; ROS time of the first pause (stamps and bag record times)
  min_rotation_deg: 6.0        # every pose differs from every earlier one by this rotation...
  min_translation_mm: 6.0      # ...or this translation (the calibrator's auto mode takes each pause as a sample)
  max_attempts: 20000          # pose draws before giving up (ranges too tight for the target to stay in view)

camera:
  left_file: config/simulation/endoscope_left.yaml    # camera_calibration YAML (intrinsics, distortion)
  right_file: config/simulation/endoscope_right.yaml  # "" = mono
  left_frame: jhu_daVinci_left_optical                # optical frames (REP-103: z forward)
  right_frame: jhu_daVinci_right_optical
  left_image_topic: /jhu_daVinci/left/image_raw       # sensor_msgs/Image mono8, and camera_info beside it
  left_info_topic: /jhu_daVinci/left/camera_info
  right_image_topic: /jhu_daVinci/right/image_raw
  right_info_topic: /jhu_daVinci/right/camera_info
  left_T_right: {translation: [0.0050, 0.0001, -0.0002], rotation: [0.0017, -0.0087, 0.0003, 0.99996]}  # stereo
                               # extrinsic: right camera in the left frame (5 mm baseline, 1 deg toe-in), ground truth
  stereo_tf: true              # publish the stereo calibration's extrinsic as static TF left_frame -> right_frame
  stereo_tf_error: [0.02, 0.02]  # [deg, mm] 1-sigma error of that published extrinsic against the truth
  images_per_pause: 2          # stereo pairs recorded per pause, centred in it (a real camera streams; the bag keeps a few)
  images_per_move: 1           # pairs recorded while moving (the calibrator must reject them as moving)
  rate_hz: 10.0                # Hz; spacing of the images of one pause
  latency_s: 0.03              # s; record time minus image stamp (capture to message)
  stamp_offset_s: 0.0          # s; image stamp minus capture instant: a camera whose stamps are late by this (a
                               # driver stamping on arrival), the time offset the calibration has to estimate; the
                               # image is recorded at capture + max(latency_s, stamp_offset_s)
  blur_px: 0.8                 # Gaussian blur sigma of the rendered images (px)
  noise: 2.0                   # Gaussian intensity noise sigma (grey levels of 255)
  supersample: 3               # render_target rays per pixel along each axis
  margin_px: 12.0              # every target point stays this far inside both images
  max_obliquity_deg: 55.0      # and the target is seen at most this obliquely

# Ground truth hand-eye transform: pose of left_frame in effector_frame (m, [qx, qy, qz, qw]); never read by
# the pipeline (simulate_bag writes it to the truth file beside the bag).
hand_eye: {translation: [0.0025, -0.0015, 0.0040], rotation: [0.0121, -0.0046, 0.7149, 0.6991]}

target:
  file: config/targets/chessboard_9x6_2.5mm.yaml  # config/targets/*.yaml (chessboard or apriltag_grid)
  position_mm: [0.0, 0.0, 125.0]  # mm; target centre in the base frame (for the ecm model: 125 mm beyond the RCM)
  normal: [0.0, 0.0, 1.0]      # target z (into the board) in the base frame, before tilt and yaw
  tilt_deg: 15.0               # deg; tilt of the target about base x, so that views are not face-on
  yaw_deg: 20.0                # deg; rotation of the target about its normal
