<?xml version="1.0"?>
<!-- The stereo endoscope on a dVRK ECM (eye_in_hand): this package's target_detector on the rig's raw images and
     handeye_calibrator (auto mode), with the names, types and frames the dVRK really publishes. Start the dVRK
     console and the stereo video (gscam) first, then
       roslaunch handeye_ata dvrk_ecm.launch rig_name:=jhu_daVinci
     move the ECM to 10-20 poses (rotate about at least two axes), pausing at each, and call /compute_handeye
     (`rosrun handeye_ata handeye_client compute`). docs/nodes.md ("On a dVRK") lists, per dVRK version, the topics,
     types and frames these defaults follow and the dVRK files they were read from.

     The ECM pose (robot_pose):
       local     ECM/local/measured_cp: ECM_base -> ECM, without the setup joints (what dVRK's own camera registration
                 uses). The default: the setup joints' potentiometers add their noise to every sample otherwise.
       measured  ECM/measured_cp: Cart -> ECM on a patient cart with setup joints (ECM_base -> ECM without; then set
                 robot_base_frame:=ECM_base); the samples and the result's target pose are relative to that base.
       tf        TF robot_base_frame -> ECM (the console broadcasts measured_cp). Always used for dVRK 1.7 with
                 compatibility:=v1_3_0, whose geometry_msgs/Pose topics carry no stamp (the calibrator refuses them).
     The hand-eye result (ECM -> left camera) does not depend on that choice; only the base the samples are in does.

     The stereo extrinsic comes from the two camera_infos (R1^T [I | b] R2 of the stereo calibration cameracalibrator.py
     commits; a dVRK publishes no TF left -> right); stereo_extrinsic:=tf takes TF camera_frame -> camera_right_frame.
     The detector reports its poses in camera_frame and camera_right_frame whatever frame_id the images carry (gscam
     gives both channels one frame_id: /decklink_frame, /camera_frame).
     Overlay: config/dvrk_ecm.yaml (stillness and auto-mode thresholds for the ECM). -->
<launch>
  <!-- ==== the dVRK ==== -->
  <arg name="dvrk_version" default="2.2" doc="1.7 | 2.0 | 2.1 | 2.2 | 2.3 (topic names, message types, video names)"/>
  <arg name="compatibility" default="v1_4_0"
       doc="dVRK 1.7 only, dvrk_console_json -c: v1_4_0 (PoseStamped, the default) | v1_3_0 (Pose, no stamp: TF is used) | crtk_alpha (TransformStamped measured_cp)"/>
  <arg name="arm" default="ECM" doc="the arm holding the endoscope"/>
  <arg name="robot_pose" default="local" doc="local | measured | tf (see above)"/>

  <arg name="_crtk" value="$(eval str(dvrk_version) != '1.7' or str(compatibility) == 'crtk_alpha')"/>
  <arg name="_ns" value="$(eval '/dvrk/' + arm if str(dvrk_version) == '1.7' else '/' + arm)"/>
  <arg name="_use_tf" value="$(eval str(robot_pose) == 'tf' or (str(dvrk_version) == '1.7' and str(compatibility) == 'v1_3_0'))"/>
  <arg name="_local_topic" value="$(eval _ns + ('/local/measured_cp' if _crtk else '/position_cartesian_local_current'))"/>
  <arg name="_measured_topic" value="$(eval _ns + ('/measured_cp' if _crtk else '/position_cartesian_current'))"/>
  <arg name="robot_pose_topic" default="$(eval _measured_topic if str(robot_pose) == 'measured' else _local_topic)"
       doc="PoseStamped or TransformStamped of the tip; the default follows dvrk_version, compatibility, robot_pose"/>
  <arg name="robot_base_frame" default="$(eval 'Cart' if str(robot_pose) == 'measured' else arm + '_base')"
       doc="the base the robot poses are in: ARM_base (local, tf) or Cart (measured, with setup joints)"/>
  <arg name="robot_effector_frame" default="$(arg arm)" doc="the endoscope tip: the parent of the result"/>
  <!-- dVRK 1.7 (cisst-ros 1.5.0) labels its PoseStamped with the arm's own name, not the base: no frame check then. -->
  <arg name="check_robot_pose_frame" default="$(eval not (str(dvrk_version) == '1.7' and str(compatibility) == 'v1_4_0'))"
       doc="warn while the robot pose messages are not in robot_base_frame"/>

  <!-- ==== the video ==== -->
  <arg name="rig_name" default="jhu_daVinci"
       doc="the stereo rig's name: rig_name of dvrk-ros up to 2.2, stereo_rig_name of dvrk_video 2.3"/>
  <arg name="video" default="$(eval 'dvrk_video' if str(dvrk_version) == '2.3' else 'decklink')"
       doc="decklink (up to 2.2, gscam_decklink_stereo.launch: /RIG/left/decklink/RIG_left/image_raw) | usb (up to 2.2, gscam_stereo.launch: /RIG/left/image_raw) | dvrk_video (2.3, gscam_decklink_stereo.launch: /RIG/left/image_raw)"/>
  <arg name="_camera_ns" value="$(eval '/' + rig_name + '/left/decklink/' + rig_name + '_left' if str(video) == 'decklink' else '/' + rig_name + '/left')"/>
  <arg name="_camera_right_ns" value="$(eval '/' + rig_name + '/right/decklink/' + rig_name + '_right' if str(video) == 'decklink' else '/' + rig_name + '/right')"/>
  <arg name="left_image" default="$(arg _camera_ns)/image_raw" doc="raw (unrectified) left images"/>
  <arg name="left_camera_info" default="$(arg _camera_ns)/camera_info" doc="its camera_info (K, D; R, P of the stereo calibration)"/>
  <arg name="right_image" default="$(arg _camera_right_ns)/image_raw" doc="raw right images"/>
  <arg name="right_camera_info" default="$(arg _camera_right_ns)/camera_info"
       doc="the right camera_info (raw K, D and the stereo calibration's R, P)"/>
  <arg name="camera_frame" default="$(arg rig_name)_left_optical"
       doc="the left camera's optical frame: the child of the result (the detector reports its poses in it)"/>
  <arg name="camera_right_frame" default="$(arg rig_name)_right_optical" doc="the right camera's optical frame"/>
  <arg name="stereo_extrinsic" default="camera_info" doc="camera_info (both camera_infos) | tf (TF camera_frame -> camera_right_frame)"/>

  <!-- ==== the target and its detector ==== -->
  <arg name="detector" default="true" doc="true: start target_detector (stereo) on the images | false: use an external detector"/>
  <arg name="target_file" default=""
       doc="config/targets/*.yaml; empty = detector_config's target_file, else config/targets/chessboard_9x6_2.5mm.yaml"/>
  <arg name="detector_config" default="$(find handeye_ata)/config/target_detector.yaml" doc="target_detector parameter file"/>
  <!-- target_detector's settings (config/target_detector.yaml; target_detector.launch's arguments of the same names):
       empty = detector_config's value. stereo, left_camera_frame and right_camera_frame follow this file's arguments. -->
  <arg name="rectified" default="" doc="images are rectified: project with P, no distortion (true | false)"/>
  <arg name="left_camera_file" default="" doc="stereo: a left camera calibration file instead of camera_info"/>
  <arg name="right_camera_file" default="" doc="stereo: a right camera calibration file instead of camera_info"/>
  <arg name="sync" default="" doc="stereo pairing: approximate | exact (message_filters)"/>
  <arg name="sync_queue_size" default="" doc="stereo pairing: images kept per camera"/>
  <arg name="sync_max_interval_s" default="" doc="approximate pairing: largest stamp difference in a pair (s)"/>
  <arg name="max_rate_hz" default="" doc="detect at most this often (Hz, by the image stamps); 0 = every image"/>
  <arg name="status_rate_hz" default="" doc="publish ~status at least this often (Hz)"/>
  <arg name="image_transport" default="" doc="transport of the image topics: raw, compressed, ... (image_transport)"/>
  <arg name="max_rms_px" default="" doc="detection: largest reprojection RMS (px)"/>
  <arg name="max_obliquity_deg" default="" doc="detection: largest angle of the target from face-on (deg)"/>
  <arg name="track" default="" doc="detection: search first where the board was in the previous image (true | false)"/>
  <arg name="chessboard_quick" default="" doc="detection: the quick chessboard finder first (true | false)"/>
  <arg name="chessboard_sb" default="" doc="detection: findChessboardCornersSB (true) or findChessboardCorners (false)"/>
  <arg name="chessboard_sb_accuracy" default="" doc="detection: SB's CALIB_CB_ACCURACY (true | false)"/>
  <arg name="chessboard_fast_check" default="" doc="detection: the classic finder's CALIB_CB_FAST_CHECK (true | false)"/>
  <arg name="subpix_window_px" default="" doc="detection: cornerSubPix half window at 640 px width (px); 0 = none"/>
  <arg name="chessboard_search_width_px" default="" doc="detection: search wider images scaled to this width (px)"/>
  <arg name="min_tags" default="" doc="detection: apriltag_grid: fewest tags for a pose"/>
  <arg name="max_hamming" default="" doc="detection: apriltag_grid: most corrected bits of a tag (0..2)"/>
  <arg name="quad_decimate" default="" doc="detection: libapriltag quad_decimate (>= 1); 0 = automatic"/>
  <arg name="quad_sigma" default="" doc="detection: libapriltag quad_sigma (px)"/>
  <arg name="refine_edges" default="" doc="detection: libapriltag refine_edges (true | false)"/>
  <arg name="decode_sharpening" default="" doc="detection: libapriltag decode_sharpening"/>
  <arg name="threads" default="" doc="detection: libapriltag nthreads"/>
  <arg name="tag_edge_refine" default="" doc="detection: sub-pixel re-location of the tags' edges (true | false)"/>
  <arg name="tag_edge_reach_px" default="" doc="detection: the tag edges' profile length either side (px)"/>
  <arg name="charuco_min_markers" default="" doc="detection: charuco: markers next to an inner corner (1 | 2)"/>
  <arg name="stereo_check_enabled" default="" doc="stereo_check: check pairs against left_T_right (true | false)"/>
  <arg name="stereo_check_left_T_right" default=""
       doc="stereo_check: the right camera in the left frame, '{translation: [x, y, z], rotation: [qx, qy, qz, qw]}'"/>
  <arg name="stereo_check_max_rotation_deg" default="" doc="stereo_check: largest rotation between the poses (deg)"/>
  <arg name="stereo_check_max_translation_m" default="" doc="stereo_check: largest translation between them (m)"/>
  <arg name="target_pose_topic" default="$(eval '/target_detector/left/detection' if detector else '/' + rig_name + '/left/target_pose')"
       doc="target poses in the left camera: the detector's detections (pose, covariance, corners), or the external detector's poses when detector:=false"/>
  <arg name="target_pose_right_topic" default="$(eval '/target_detector/right/detection' if detector else '/' + rig_name + '/right/target_pose')"
       doc="target poses in the right camera"/>
  <arg name="transform_target_poses" default="false"
       doc="an external detector's poses in another frame than the camera's: false = rejected, true = transformed through TF"/>

  <!-- ==== the session ==== -->
  <arg name="mode" default="auto" doc="auto | manual"/>
  <arg name="resume" default="false" doc="reload samples_file at start-up"/>
  <arg name="samples_file" default="" doc="session samples file; empty = ~/.ros/handeye_ata/samples.yaml"/>
  <arg name="result_file" default="" doc="result file; empty = ~/.ros/handeye_ata/result.yaml"/>
  <arg name="params_file" default="$(find handeye_ata)/config/dvrk_ecm.yaml" doc="overlay of handeye_calibrator.yaml keys"/>
  <arg name="use_sim_time" default="false" doc="true when the data come from a bag played with its clock"/>
  <arg name="output" default="screen" doc="where the nodes' logs go: screen | log"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>

  <include if="$(arg detector)" file="$(find handeye_ata)/launch/target_detector.launch">
    <arg name="node_name" value="target_detector"/>
    <arg name="config" value="$(arg detector_config)"/>
    <arg name="target_file" value="$(arg target_file)"/>
    <arg name="default_target_file" value="$(find handeye_ata)/config/targets/chessboard_9x6_2.5mm.yaml"/>
    <arg name="stereo" value="true"/>
    <arg name="rectified" value="$(arg rectified)"/>
    <arg name="left_camera_file" value="$(arg left_camera_file)"/>
    <arg name="right_camera_file" value="$(arg right_camera_file)"/>
    <arg name="sync" value="$(arg sync)"/>
    <arg name="sync_queue_size" value="$(arg sync_queue_size)"/>
    <arg name="sync_max_interval_s" value="$(arg sync_max_interval_s)"/>
    <arg name="max_rate_hz" value="$(arg max_rate_hz)"/>
    <arg name="status_rate_hz" value="$(arg status_rate_hz)"/>
    <arg name="image_transport" value="$(arg image_transport)"/>
    <arg name="max_rms_px" value="$(arg max_rms_px)"/>
    <arg name="max_obliquity_deg" value="$(arg max_obliquity_deg)"/>
    <arg name="track" value="$(arg track)"/>
    <arg name="chessboard_quick" value="$(arg chessboard_quick)"/>
    <arg name="chessboard_sb" value="$(arg chessboard_sb)"/>
    <arg name="chessboard_sb_accuracy" value="$(arg chessboard_sb_accuracy)"/>
    <arg name="chessboard_fast_check" value="$(arg chessboard_fast_check)"/>
    <arg name="subpix_window_px" value="$(arg subpix_window_px)"/>
    <arg name="chessboard_search_width_px" value="$(arg chessboard_search_width_px)"/>
    <arg name="min_tags" value="$(arg min_tags)"/>
    <arg name="max_hamming" value="$(arg max_hamming)"/>
    <arg name="quad_decimate" value="$(arg quad_decimate)"/>
    <arg name="quad_sigma" value="$(arg quad_sigma)"/>
    <arg name="refine_edges" value="$(arg refine_edges)"/>
    <arg name="decode_sharpening" value="$(arg decode_sharpening)"/>
    <arg name="threads" value="$(arg threads)"/>
    <arg name="tag_edge_refine" value="$(arg tag_edge_refine)"/>
    <arg name="tag_edge_reach_px" value="$(arg tag_edge_reach_px)"/>
    <arg name="charuco_min_markers" value="$(arg charuco_min_markers)"/>
    <arg name="stereo_check_enabled" value="$(arg stereo_check_enabled)"/>
    <arg name="stereo_check_left_T_right" value="$(arg stereo_check_left_T_right)"/>
    <arg name="stereo_check_max_rotation_deg" value="$(arg stereo_check_max_rotation_deg)"/>
    <arg name="stereo_check_max_translation_m" value="$(arg stereo_check_max_translation_m)"/>
    <arg name="left_image" value="$(arg left_image)"/>
    <arg name="left_camera_info" value="$(arg left_camera_info)"/>
    <arg name="right_image" value="$(arg right_image)"/>
    <arg name="right_camera_info" value="$(arg right_camera_info)"/>
    <arg name="left_camera_frame" value="$(arg camera_frame)"/>
    <arg name="right_camera_frame" value="$(arg camera_right_frame)"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <include file="$(find handeye_ata)/launch/calibrate.launch">
    <arg name="setup" value="eye_in_hand"/>
    <arg name="robot_base_frame" value="$(arg robot_base_frame)"/>
    <arg name="robot_effector_frame" value="$(arg robot_effector_frame)"/>
    <arg name="camera_frame" value="$(arg camera_frame)"/>
    <arg name="camera_right_frame" value="$(arg camera_right_frame)"/>
    <arg name="robot_source" value="$(eval 'tf' if _use_tf else 'topic')"/>
    <arg name="robot_pose_topic" value="$(arg robot_pose_topic)"/>
    <arg name="check_robot_pose_frame" value="$(arg check_robot_pose_frame)"/>
    <arg name="target_source" value="topic"/>
    <arg name="target_pose_topic" value="$(arg target_pose_topic)"/>
    <arg name="target_pose_right_topic" value="$(arg target_pose_right_topic)"/>
    <arg name="transform_target_poses" value="$(arg transform_target_poses)"/>
    <arg name="camera_info_topic" value="$(eval left_camera_info if str(stereo_extrinsic) == 'camera_info' else '')"/>
    <arg name="camera_right_info_topic" value="$(eval right_camera_info if str(stereo_extrinsic) == 'camera_info' else '')"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="resume" value="$(arg resume)"/>
    <arg name="samples_file" value="$(arg samples_file)"/>
    <arg name="result_file" value="$(arg result_file)"/>
    <arg name="params_file" value="$(arg params_file)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
</launch>
