# target_detector node parameters (private namespace ~), loaded by launch/target_detector.launch, whose arguments of
# the same names (detection.KEY: KEY; stereo_check.KEY: stereo_check_KEY) override them when given (dvrk_ecm.launch
# passes them on). Every key but target_file is optional; the value shown is the default. detect_target --config FILE
# reads the `detection:` block of this file, so the node and the offline tool can share one file.
#
# Topics (mono, stereo: false):
#   in:  image (sensor_msgs/Image, via image_transport), camera_info (sensor_msgs/CameraInfo)
#   out: ~target_pose (geometry_msgs/PoseStamped, only for accepted detections), ~target_pose_with_covariance
#        (geometry_msgs/PoseWithCovarianceStamped, the same with the pose's covariance in ROS's convention),
#        ~detection (handeye_ata/TargetDetection, every processed image: pose, covariance, corners, camera model),
#        ~debug_image (sensor_msgs/Image bgr8, only while subscribed), ~status (handeye_ata/TargetDetectorStatus,
#        counters of every outcome)
# Topics (stereo: true): left/image, left/camera_info, right/image, right/camera_info in;
#   ~left/target_pose, ~right/target_pose, ~left/target_pose_with_covariance, ~right/target_pose_with_covariance,
#   ~left/detection, ~right/detection, ~left/debug_image, ~right/debug_image, ~stereo_detection
#   (handeye_ata/StereoTargetDetection), ~status out.
# Poses: pose of the target in the camera's optical frame (camera_frame / left_camera_frame / right_camera_frame, else
# the image header's frame_id) at the image's stamp.
# Covariance: from the corners' residuals and the PnP Jacobian (docs/detection.md, "The pose and its covariance");
# handeye_calibrator takes ~detection (or ~target_pose_with_covariance) as its target topic to keep it, and the
# corners, in the samples.

# target_file: the target description (config/targets/*.yaml); required. Not set here, so that a file of the user's
#   names it, or the launch file's target_file argument, or its default_target_file when neither does.
stereo: false              # true: synchronised left/right image pairs
camera_file: ""            # mono: camera calibration file instead of the camera_info topic ("" = use camera_info):
                           # YAML (.yaml, .yml) or INI (.ini: cameracalibrator.py's ost.txt), camera_calibration_parsers
left_camera_file: ""       # stereo: the same for the left camera
right_camera_file: ""      # stereo: the same for the right camera
camera_frame: ""           # mono: the optical frame the poses are reported in; "" = the image's frame_id (no leading '/')
left_camera_frame: ""      # stereo: the same for the left camera; set both when the channels share one frame_id
right_camera_frame: ""     # stereo: the same for the right camera (gscam's "/decklink_frame" or "/camera_frame" on both)
rectified: false           # images are rectified: project with camera_info's P, no distortion (pose: camera frame)
sync: approximate          # stereo pairing by message_filters: approximate (ApproximateTime) or exact (ExactTime)
sync_queue_size: 10        # message_filters queue size (messages per input)
sync_max_interval_s: 0.005 # approximate only: largest stamp difference within a pair (s); under half the frame
                           # interval. A pair is detected as soon as its second image comes; 0 = no limit (a pair
                           # then waits for the next image, ApproximateTime's own rule)
max_rate_hz: 0.0           # detect at most this often (by image stamps; 0 = every image); skipped images are counted.
                           # Whatever the rate, the detector takes the newest image (stereo: pair) when it is free
                           # and drops older ones it has not started on (counted on ~status as dropped)
status_rate_hz: 1.0        # publish ~status at least this often (and after every bad input)
# image_transport: raw     # (image_transport's own parameter) transport of the image topics: raw, compressed, ...

detection:
  max_rms_px: 1.0              # reject when the reprojection RMS exceeds this (px)
  max_obliquity_deg: 65.0      # reject when the target normal is further than this from the line of sight (deg)
  track: true                  # chessboard, apriltag_grid: search first where the board was in the camera's previous
                               # image, scaled to its size there; the whole image when it is not found there
  chessboard_quick: true       # first findChessboardCorners with its global thresholds and CALIB_CB_FAST_CHECK (a few
                               # ms); the finder below only when that finds nothing
  chessboard_sb: true          # chessboard corners by findChessboardCornersSB (true) or findChessboardCorners (false)
  chessboard_sb_accuracy: false  # SB only: CALIB_CB_ACCURACY (slower; cornerSubPix refines anyway)
  chessboard_fast_check: true  # classic only: CALIB_CB_FAST_CHECK (quick rejection of images without a board)
  subpix_window_px: 5          # cornerSubPix half window (px) at 640 px image width, scaled with the width, capped at
                               # 40 % of a square; 0 = no cornerSubPix
  chessboard_search_width_px: 1000  # search wider images scaled to this width, refine at full size (px; 0 = off)
  min_tags: 1                  # apriltag_grid: fewer of the board's tags seen = rejected (too few corners)
  max_hamming: 1               # apriltag_grid: accept tags decoded with at most this many corrected bits (0..2)
  quad_decimate: 0.0           # libapriltag quad_decimate (>= 1; 1 = full resolution) for the tag search, corners
                               # refined at full resolution; 0 = automatic: one step per 640 px of image width, and
                               # in a tracked board's region as its smallest tag cell allows (3 px or more, at most 4)
  quad_sigma: 0.0              # libapriltag quad_sigma: Gaussian blur before quad detection (px)
  refine_edges: true           # libapriltag refine_edges
  decode_sharpening: 0.25      # libapriltag decode_sharpening
  threads: 1                   # libapriltag nthreads
  tag_edge_refine: true        # re-locate each tag's black-square edges with sub-pixel profiles (more accurate)
  tag_edge_reach_px: 12.0      # edge profile length either side (px), capped at 1/2 tag cell inside, 1 cell outside
  charuco_min_markers: 2       # charuco: an inner corner is used when this many of its 2 neighbouring markers are seen

stereo_check:
  enabled: false               # reject pairs whose left and right poses disagree with the stereo extrinsic
  left_T_right:                # pose of the right camera in the left camera frame (as a samples file's `stereo`)
    translation: [0.0, 0.0, 0.0]          # metres
    rotation: [0.0, 0.0, 0.0, 1.0]        # [qx, qy, qz, qw]
  max_rotation_deg: 0.5        # largest rotation between left_T_target and left_T_right * right_T_target (deg)
  max_translation_m: 0.002     # largest translation between them (m)
