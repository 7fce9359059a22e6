# Parameters of the calibration node (handeye_calibrator) and of handeye_from_bag, which reads this file
# with --params. Every key is optional; the value shown is the default. Units are in the key names.
# The launch files load this file into the node's private namespace, then set their <arg>s on top.
# An unknown key is an error (a typo never passes silently).

# ---- setup and frames -----------------------------------------------------------------------------
setup: eye_in_hand                # eye_in_hand (camera on the effector) | eye_on_base (camera fixed, target on the effector)
# Frame names may be given with a leading '/' (tf1, gscam); it is dropped, as tf2 wants.
robot_base_frame: base            # robot base frame (the TF parent of the result for eye_on_base); robot pose messages
                                  # should be in it (check_robot_pose_frame)
robot_effector_frame: tool        # end-effector frame (the TF parent of the result for eye_in_hand)
camera_frame: camera              # left (or only) camera optical frame: the TF child of the result
camera_right_frame: ""            # right camera optical frame (stereo); empty = mono
target_frame: target              # calibration target frame (labels the samples; used by target_source: tf)

# ---- inputs ---------------------------------------------------------------------------------------
# Topic names resolve like any node's (relative to its namespace; <remap> works on them); handeye_from_bag
# reads them as global names.
robot_source: tf                  # tf: robot_base_frame -> robot_effector_frame from /tf | topic: robot_pose_topic
robot_pose_topic: robot_pose      # pose of the effector in the base, geometry_msgs/PoseStamped or TransformStamped
                                  # (geometry_msgs/Pose has no stamp and is refused; see docs/nodes.md, "Inputs")
target_source: topic              # topic: target_pose_topic | tf: camera_frame -> target_frame from /tf (aruco_ros, apriltag_ros; mono)
check_robot_pose_frame: true      # warn (~status, log) while robot pose messages have another frame_id than
                                  # robot_base_frame (a dVRK arm on setup joints: measured_cp in Cart); they are used anyway
target_pose_topic: target_pose    # pose of the target in the left camera: PoseStamped, TransformStamped,
                                  # PoseWithCovarianceStamped (its covariance kept) or handeye_ata/TargetDetection
                                  # (target_detector's ~detection: covariance, corners and camera model kept)
target_pose_right_topic: ""       # the same in the right camera; empty = mono (needs camera_right_frame)
transform_target_poses: false     # a target pose whose frame_id is not its camera frame: false = rejected
                                  # (wrong_frame), true = brought into the camera frame through TF at its stamp (/tf)
camera_info_topic: ""             # stereo: sensor_msgs/CameraInfo of the left camera (its rectification R)...
camera_right_info_topic: ""       # ...and of the right one (R, P): the calibrated pair's extrinsic R1^T [I | b] R2
stereo_baseline_m: 0.0            # m; last resort for the stereo extrinsic (right camera at [b, 0, 0] in the left); 0 = unset
                                  # (the extrinsic comes from TF camera_frame -> camera_right_frame first, then the
                                  # two camera_infos; TF from /tf_static, or /tf too when robot or target come from TF)

# ---- pairing: a sample is a camera observation and the robot pose interpolated at its stamp --------
# Every decision follows the stamps of the messages, not when they arrive or the node's clock, so that the live node
# takes the samples handeye_from_bag takes from the same bag: an observation is decided once the robot poses have
# passed its stillness window (and, stereo, a right observation at or after it has come); until then it waits, so
# that messages arriving late or interleaved otherwise are sorted in. This holds while the robot poses and the right
# camera reach the node less than max_wait_s behind the (left) camera and every observation less than max_age_s
# behind the robot poses of its stamp (the detector's latency).
mode: manual                      # manual (~take_sample takes the next pause) | auto (take when still and far from every sample)
max_gap_s: 0.05                   # s; the robot poses interpolated between may be at most this far apart
max_age_s: 2.0                    # s; how late (behind the robot poses of its stamp) an observation may arrive and still
                                  # join its pause: more than the detector's latency and the camera's period; a pause the
                                  # camera stopped in ends when the robot poses are this far past its last observation's
                                  # stillness window, and an observation stamped before that which comes later is stale
max_wait_s: 0.5                   # s; a waiting observation is decided anyway once the newest camera stamp (left or
                                  # right) is this far past it: extrapolation without robot poses after it,
                                  # no_right_match without a right observation (a stream that stopped or lags)
max_future_s: 10.0                # s; a robot pose, TF transform or observation stamped further ahead of the clock is refused
                                  # (counted as future: one would hide every later TF as old data); a clock jumping back
                                  # by more than 1 s (a bag played again) clears the buffers
history_s: 10.0                   # s; robot poses kept for pairing (at least 2 x max_age_s)
still_window_s: 0.2               # s; stillness window centred on the camera stamp; 0 = no stillness gate
still_rotation_deg: 0.1           # deg; the robot may rotate at most this much within the window...
still_translation_mm: 0.5         # mm; ...and move at most this far
stereo_tolerance_s: 0.005         # s; left and right stamps at most this far apart form one stereo observation
quaternion_tolerance: 0.001       # largest accepted | |q| - 1 | of a received quaternion
auto_min_rotation_deg: 5.0        # deg; auto: take a pose rotated at least this much from every sample taken...
auto_min_translation_mm: 10.0     # mm; ...or moved at least this far from every sample taken
stereo_check_rotation_deg: 0.5    # deg; stereo: a pair whose left pose differs from extrinsic * right pose by more...
stereo_check_translation_mm: 2.0  # mm; ...or by more than this is rejected (stereo_inconsistent); 0 and 0 = no check;
                                  # a pause waits for the stereo extrinsic (TF, camera_info, stereo_baseline_m) to be
                                  # checked; only at /compute_handeye (a bag's end) without one is it taken unchecked,
                                  # with a warning in ~status

# ---- pauses: a sample is the robust average of the still observations of one pause of the robot ----
# The valid observations (still robot, stereo pair matched) form one pause while they lie within pause_window_s of its
# first and their robot poses within pause_max_rotation_deg / pause_max_translation_mm of its first's. The pause ends
# when one does not; when the robot has left its pose (an observation the stillness gate rejects with the robot away;
# an encoder's jitter that trips the gate where the robot stands only loses that observation); when
# pause_max_observations are in; in manual mode, once it holds pause_min_observations with one taken at or after the
# ~take_sample request; when the camera stopped (max_age_s); and at /compute_handeye (handeye_from_bag: the bag's
# end). Then, for stereo, each pair whose left and right poses disagree through the stereo extrinsic by more than
# stereo_check_* is left out (stereo_inconsistent; a pause waits for the extrinsic rather than skip this check), and
# the consensus of the rest (the largest group agreeing with one observation within pause_max_*, a strict majority)
# is averaged into the sample, which keeps their number (observations) and their spread (camera_scatter: the camera's
# jitter). An observation that disagrees with the consensus is rejected (inconsistent): a glitched message neither
# becomes a sample nor moves it. A pause with fewer than pause_min_observations agreeing gives none (short_pause,
# counted in pauses_refused): a single observation is never a sample unless pause_min_observations is 1.
pause_max_observations: 150       # observations averaged into one sample at most; 1 = every valid pair on its own
                                  # (with pause_min_observations 1)
pause_window_s: 5.0               # s; the observations of one pause lie within this time of its first (a longer stay
                                  # gives more pauses: in auto mode the later ones are too close to be taken)
pause_min_observations: 2         # a pause with fewer agreeing observations gives no sample (short_pause); 1 = a single
                                  # observation may be one (continuous collection while moving: still_window_s 0 and
                                  # pause_max_observations 1)
pause_max_rotation_deg: 0.5       # deg; the observations of one pause agree within this rotation (robot pose and every
                                  # camera pose)...
pause_max_translation_mm: 2.0     # mm; ...and this translation (cameras: or within 5 median spreads of the pause)

# ---- time offset between camera and robot stamps (docs/file_formats.md, result file time_offset) -----------
# The offset d = camera stamp minus robot stamp of the same instant (a camera driver that stamps on arrival: its
# latency). An observation stamped t is paired with the robot pose at t - d. With the right offset, samples may be
# taken while the robot moves (continuous collection: mode auto, still_window_s 0, pause_max_observations 1 and
# pause_min_observations 1: each observation a sample of its own).
time_offset_s: 0.0                # s, or auto: the last estimate (time_offset_file at start-up, then every estimate
                                  # the node makes applies to the observations after it)
time_offset_file: ""              # where auto reads the estimate at start-up (a result file's time_offset.estimate,
                                  # e.g. written by handeye_time_offset --output); empty = none: 0 until the node's
                                  # own estimate, or with resume: true the estimate in this session's result_file
estimate_time_offset: false       # true: /compute_handeye also estimates the offset from the robot and camera streams
                                  # of the last time_offset_history_s (needs moves in view of the camera) and reports it
                                  # in the result; handeye_from_bag uses the whole bag, and with auto pairs it again
time_offset_history_s: 60.0       # s; how much of both streams the node keeps for the estimate
time_offset_max_s: 0.5            # s; the estimate searches offsets within +- this

# ---- files and outputs ----------------------------------------------------------------------------
samples_file: ""                  # session samples file, rewritten on every sample; empty = $ROS_HOME/handeye_ata/samples.yaml (~/.ros)
result_file: ""                   # result written by /compute_handeye; empty = $ROS_HOME/handeye_ata/result.yaml
resume: false                     # true: reload samples_file at start-up; false: an old samples_file is kept as a backup
publish_tf: true                  # publish the result as a static TF parent -> camera_frame (stereo: and parent ->
                                  # camera_right_frame, unless the stereo extrinsic came from TF, which holds it already)
status_rate_hz: 2.0               # Hz; rate of the ~status topic
take_timeout_s: 2.0               # s (wall time); how long ~take_sample waits for a pause to hold pause_min_observations
compute_service: /compute_handeye # the compute service: absolute, relative, or ~compute_handeye (under the node)

# ---- solver ---------------------------------------------------------------------------------------
solver_config: ""                 # a solver settings file (format of config/calibration.yaml); empty = built-in defaults
# solver: {method: ata}           # solver settings (keys of config/calibration.yaml) on top of solver_config;
                                  # the launch files load config/calibration.yaml here

# ---- next-best pose ------------------------------------------------------------------------------
# Where one more sample would shrink the hand-eye covariance most, published on ~next_pose (PoseStamped of the
# effector in robot_base_frame), ~next_pose_marker (a ghost camera frustum) and in ~status; ~suggest_next_pose
# computes it on request (auto_collect drives an arm through it), ~teach_corner adds the robot's position to the box.
next_pose:
  workspace: none                 # none (off) | rcm (an RCM chain such as the dVRK ECM, in joint limits and the box if
                                  # given) | box (eye_in_hand: poses looking at the target from inside the box) | file
  candidates: 1000                # candidate poses scored per suggestion
  seed: 1                         # random seed of the candidates (plus the number of samples)
  criterion: a_optimal            # a_optimal (summed variances in goal units) | d_optimal (log det of the covariance)
                                  # | balanced (the relative drops of rotation and of translation averaged)
  goal_rotation_deg: 0.05         # deg; the 1-sigma per axis to reach (and the a_optimal weight of rotation)
  goal_translation_mm: 0.1        # mm; likewise for translation
  min_gain: 0.02                  # a best pose lowering the equivalent 1-sigma by less than this (fraction): enough
  prior_hand_eye: {translation: [0.0, 0.0, 0.0], rotation: [0.0, 0.0, 0.0, 1.0]}  # before a calibration: the guessed
                                  # pose of camera_frame in the parent frame (m, [qx, qy, qz, qw]), e.g. from the CAD
  prior_rotation_deg: 10.0        # deg; 1-sigma of that guess (a prior until the first calibration; the target must
                                  # also stay in view with the guess off by this along any axis)
  prior_translation_mm: 20.0      # mm
  margin_px: 12.0                 # px; every target point this far inside the image(s) at a candidate pose
  max_obliquity_deg: 55.0         # deg; the target seen at most this obliquely
  avoid_rotation_deg: 3.0         # deg; where ~take_sample found no valid pair, no pose within this rotation
  avoid_translation_mm: 3.0       # mm; and this translation of the effector is suggested again (until ~reset)
  # A revisit of a sampled pose (within the robot's repeatability) is scored by the solver's `revisits` model
  # (config/calibration.yaml: correlation, repeat_rotation_deg, repeat_translation_mm), the one the reported
  # covariance uses; ~status counts the distinct poses by it.
  target_file: ""                 # the target (config/targets/*.yaml) whose view is checked; "" = the view is not checked
  camera_file: ""                 # camera model files (camera_calibration YAML or INI); "" = from camera_info_topic
  camera_right_file: ""           # and camera_right_info_topic
  # rcm:                          # workspace rcm: the chain and its joint limits
  #   convention: simple          # simple (Rx(yaw) Ry(pitch) Tz(insertion) Rz(roll), the simulator) | dvrk_ecm (the
  #                               # dVRK ECM's DH chain, measured_cp in ECM_base)
  #   lower: [-10.0, -10.0, 50.0, -45.0]   # [yaw deg, pitch deg, insertion mm, roll deg]
  #   upper: [10.0, 10.0, 75.0, 45.0]
  #   joint_names: [outer_yaw, outer_pitch, insertion, outer_roll]  # as measured_js names them (dVRK 2.3: yaw, ...)
  #   base_T_rcm: {translation: [0, 0, 0], rotation: [0, 0, 0, 1]}      # the RCM in robot_base_frame
  #   tip_T_effector: {translation: [0, 0, 0], rotation: [0, 0, 0, 1]}  # robot_effector_frame in the chain's tip
  #                               # (dvrk_ecm: a 30 deg up endoscope Rx(-30 deg) [-0.2588190, 0, 0, 0.9659258])
  # box:                          # the effector's positions allowed (m, robot_base_frame): min and max, or corners
  #   min: [-0.02, -0.02, 0.04]
  #   max: [0.02, 0.02, 0.08]
  #   taught_points: []           # [x, y, z] corners (at least 4); ~teach_corner adds the current one
  # poses_file: ""                # workspace file: reachable poses (poses: [{translation, rotation[, joints]}])
  # look_at_max_tilt_deg: 10.0    # workspace box: the optical axis within this of the line of sight to the target
  # look_at_max_roll_deg: 180.0   # workspace box: turned about it within +-this
