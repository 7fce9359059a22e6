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
                                  # (geometry_msgs/Pose has no stamp and is refused; see README, dVRK)
target_source: topic              # topic: target_pose_topic | tf: camera_frame -> target_frame from /tf (aruco_ros, apriltag_ros; mono)
check_robot_pose_frame: true      # warn (~status, log) while robot pose messages have another frame_id than
                                  # robot_base_frame (a dVRK arm on setup joints: measured_cp in Cart); they are used anyway
target_pose_topic: target_pose    # pose of the target in the left camera, PoseStamped or TransformStamped
target_pose_right_topic: ""       # the same in the right camera; empty = mono (needs camera_right_frame)
transform_target_poses: false     # a target pose whose frame_id is not its camera frame: false = rejected
                                  # (wrong_frame), true = brought into the camera frame through TF at its stamp (/tf)
camera_info_topic: ""             # stereo: sensor_msgs/CameraInfo of the left camera (its rectification R)...
camera_right_info_topic: ""       # ...and of the right one (R, P): the calibrated pair's extrinsic R1^T [I | b] R2
stereo_baseline_m: 0.0            # m; last resort for the stereo extrinsic (right camera at [b, 0, 0] in the left); 0 = unset
                                  # (the extrinsic comes from TF camera_frame -> camera_right_frame first, then the
                                  # two camera_infos; TF from /tf_static, or /tf too when robot or target come from TF)

# ---- pairing: a sample is a camera observation and the robot pose interpolated at its stamp --------
mode: manual                      # manual (~take_sample takes the next valid pair) | auto (take when still and far from every sample)
max_gap_s: 0.05                   # s; the robot poses interpolated between may be at most this far apart
max_age_s: 0.5                    # s; an observation this much older than the newest robot pose is stale
max_wait_s: 0.5                   # s; how long an observation waits for robot poses after its stamp (else extrapolation)
history_s: 10.0                   # s; robot poses kept for pairing (at least 2 x max_age_s)
still_window_s: 0.2               # s; stillness window centred on the camera stamp; 0 = no stillness gate
still_rotation_deg: 0.1           # deg; the robot may rotate at most this much within the window...
still_translation_mm: 0.5         # mm; ...and move at most this far
stereo_tolerance_s: 0.005         # s; left and right stamps at most this far apart form one stereo observation
quaternion_tolerance: 0.001       # largest accepted | |q| - 1 | of a received quaternion
auto_min_rotation_deg: 5.0        # deg; auto: take a pose rotated at least this much from every sample taken...
auto_min_translation_mm: 10.0     # mm; ...or moved at least this far from every sample taken

# ---- files and outputs ----------------------------------------------------------------------------
samples_file: ""                  # session samples file, rewritten on every sample; empty = $ROS_HOME/handeye_ata/samples.yaml (~/.ros)
result_file: ""                   # result written by /compute_handeye; empty = $ROS_HOME/handeye_ata/result.yaml
resume: false                     # true: reload samples_file at start-up; false: an old samples_file is kept as a backup
publish_tf: true                  # publish the result as a static TF parent -> camera_frame (stereo: and parent ->
                                  # camera_right_frame, unless the stereo extrinsic came from TF, which holds it already)
status_rate_hz: 2.0               # Hz; rate of the ~status topic
take_timeout_s: 2.0               # s (wall time); how long ~take_sample waits for a valid pair
compute_service: /compute_handeye # the compute service: absolute, relative, or ~compute_handeye (under the node)

# ---- solver ---------------------------------------------------------------------------------------
solver_config: ""                 # a solver settings file (format of config/calibration.yaml); empty = built-in defaults
# solver: {method: ata}           # solver settings (keys of config/calibration.yaml) on top of solver_config;
                                  # the launch files load config/calibration.yaml here
