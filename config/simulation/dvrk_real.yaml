# simulate_bag profile "dvrk_real" (--profile dvrk_real): the session of the "ecm" profile (ecm.yaml documents the
# keys they share) as a real dVRK 2.2 publishes it, with setup joints and a DeckLink stereo video through gscam, so
# that launch/dvrk_ecm.launch runs on it with its defaults:
#   /tf                      Cart -> ECM (the ECM's measured_cp) and Cart -> ECM_base (the setup joints'), 50 Hz
#   /ECM/measured_cp         geometry_msgs/PoseStamped, the tip in Cart (rebased through the setup joints), 100 Hz
#   /ECM/local/measured_cp   the tip in ECM_base; /SUJ/ECM/measured_cp: ECM_base in Cart; /ECM/measured_js
#   /jhu_daVinci/{left,right}/decklink/jhu_daVinci_{left,right}/image_raw and camera_info: raw images, frame_id
#                            /decklink_frame on both channels, camera_info with the raw K, D and the R, P of OpenCV's
#                            stereoRectify of the calibrated pair (what cameracalibrator.py commits; R is not I)
#   no TF left -> right, nothing on /tf_static.
# Sources of these names: docs/nodes.md, "Where these names come from". The keys below that ecm.yaml does not have
# are documented here; left out of another profile's file, they keep that profile's behaviour (the default shown in
# brackets).

seed: 1                        # random seed of poses, noise and images (the same seed gives the same bag)

robot:
  model: ecm                   # ecm: RCM chain (yaw, pitch, insertion, roll) | cartesian: free 6-DoF poses (kuka.yaml)
  world_frame: Cart            # the setup joints' cart
  base_frame: ECM_base         # the arm's base frame; for the ecm model its origin is the RCM
  effector_frame: ECM          # the endoscope tip frame (z along the shaft, out of the tip)
  world_T_base: {translation: [0.0, 0.35, 0.60], rotation: [1.0, 0.0, 0.0, 0.0]}  # the setup joints' pose of the
                               # base (m, [qx, qy, qz, qw])
  world_tf: dynamic            # static: world -> base on /tf_static | dynamic: on /tf with the arm, as the setup
                               # joints' measured_cp [static]
  world_jitter: [0.005, 0.02]  # [deg, mm] 1-sigma per axis of white noise per message on the setup joints' reported
                               # world -> base (potentiometers): in measured_cp and TF, not in local/measured_cp [0, 0]
  effector_tf_parent: world    # base | world: the TF parent of effector_frame (a dVRK with setup joints: Cart) [base]
  pose_topic: /ECM/measured_cp # geometry_msgs/PoseStamped of effector_frame...
  pose_frame: world            # ...in base_frame or world_frame (with setup joints the dVRK rebases it to Cart) [base]
  local_pose_topic: /ECM/local/measured_cp  # PoseStamped of effector_frame in base_frame; "" = none [""]
  world_pose_topic: /SUJ/ECM/measured_cp    # PoseStamped of base_frame in world_frame (setup joints); "" = none [""]
  joint_topic: /ECM/measured_js  # sensor_msgs/JointState (outer_yaw, outer_pitch, insertion, outer_roll; rad, m); "" = none
  rate_hz: 100.0               # Hz; measured_cp, local/measured_cp, measured_js (dvrk_console_json -p 0.01)
  tf_rate_hz: 50.0             # Hz; TF, a divisor of rate_hz (dvrk_console_json -P 0.02) [rate_hz]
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
  left_frame: jhu_daVinci_left_optical   # optical frames (REP-103: z forward), the truth's names: those
  right_frame: jhu_daVinci_right_optical  # dvrk_ecm.launch gives the detector (camera_frame, camera_right_frame)
  image_frame_id: /decklink_frame         # frame_id of both channels' images (gscam's); "" = left/right_frame [""]
  left_image_topic: /jhu_daVinci/left/decklink/jhu_daVinci_left/image_raw    # dVRK 2.2 gscam_decklink_stereo.launch
  left_info_topic: /jhu_daVinci/left/decklink/jhu_daVinci_left/camera_info
  right_image_topic: /jhu_daVinci/right/decklink/jhu_daVinci_right/image_raw
  right_info_topic: /jhu_daVinci/right/decklink/jhu_daVinci_right/camera_info
  left_T_right: {translation: [0.0050, 0.0001, -0.0002], rotation: [0.0017, -0.0087, 0.0003, 0.99996]}  # stereo
                               # extrinsic: right camera in the left frame (5 mm baseline, 1 deg toe-in), ground truth
  rectification: stereo_rectify  # none: camera_info R and P as the camera files | stereo_rectify: OpenCV's
                               # stereoRectify of the stereo calibration (zero disparity, alpha 0), as cameracalibrator.py [none]
  stereo_tf: false             # a dVRK publishes no TF left -> right
  stereo_tf_error: [0.01, 0.01]  # [deg, mm] 1-sigma per axis error of the stereo calibration (here: in camera_info)
  images_per_pause: 2          # stereo pairs recorded per pause, centred in it (a real camera streams; the bag keeps a few)
  images_per_move: 1           # pairs recorded while moving (the calibrator must reject them as moving)
  rate_hz: 10.0                # Hz; spacing of the images of one pause
  latency_s: 0.03              # s; record time minus image stamp (capture to message)
  stamp_offset_s: 0.0          # s; image stamp minus capture instant (stamps late by this: the time offset to estimate)
  blur_px: 0.8                 # Gaussian blur sigma of the rendered images (px)
  noise: 2.0                   # Gaussian intensity noise sigma (grey levels of 255)
  supersample: 3               # render_target rays per pixel along each axis
  margin_px: 12.0              # every target point stays this far inside both images
  max_obliquity_deg: 55.0      # and the target is seen at most this obliquely

# Ground truth hand-eye transform (the same as ecm.yaml's): pose of left_frame in effector_frame (m, [qx, qy, qz, qw]); never read by
# the pipeline (simulate_bag writes it to the truth file beside the bag).
hand_eye: {translation: [0.0025, -0.0015, 0.0040], rotation: [0.0121, -0.0046, 0.7149, 0.6991]}

target:
  file: config/targets/chessboard_9x6_2.5mm.yaml  # config/targets/*.yaml (chessboard or apriltag_grid)
  position_mm: [0.0, 0.0, 125.0]  # mm; target centre in the base frame (for the ecm model: 125 mm beyond the RCM)
  normal: [0.0, 0.0, 1.0]      # target z (into the board) in the base frame, before tilt and yaw
  tilt_deg: 15.0               # deg; tilt of the target about base x, so that views are not face-on
  yaw_deg: 20.0                # deg; rotation of the target about its normal
