<!-- target_detector: pose of a calibration target in camera images (mono, or stereo pairs).
     Every parameter is documented in config/target_detector.yaml, which this file loads. Each of its settings has an
     argument of the same name here (detection.KEY: KEY; stereo_check.KEY: stereo_check_KEY) that overrides it when
     given; an argument left empty keeps the file's value. Examples:
       roslaunch handeye_ata target_detector.launch image:=/camera/image_raw camera_info:=/camera/camera_info
       roslaunch handeye_ata target_detector.launch stereo:=true left_image:=/stereo/left/image_raw \
           left_camera_info:=/stereo/left/camera_info right_image:=/stereo/right/image_raw \
           right_camera_info:=/stereo/right/camera_info max_rate_hz:=10 quad_decimate:=2
     Outputs: ~target_pose, ~target_pose_with_covariance, ~detection, ~debug_image, ~status (stereo: ~left/...,
     ~right/..., ~stereo_detection). -->
<launch>
  <arg name="node_name" default="target_detector" doc="node name (its topics are ~target_pose, ~detection, ...)"/>
  <arg name="config" default="$(find handeye_ata)/config/target_detector.yaml"
       doc="parameter file (every key documented in config/target_detector.yaml)"/>
  <arg name="target_file" default=""
       doc="the target (config/targets/*.yaml); empty = the parameter file's target_file, else default_target_file"/>
  <arg name="default_target_file" default="$(find handeye_ata)/config/targets/chessboard_9x6.yaml"
       doc="the target when neither target_file nor the parameter file names one"/>
  <arg name="output" default="screen" doc="node log: screen | log"/>
  <!-- mono -->
  <arg name="image" default="/camera/image_raw" doc="mono: the images (image_transport)"/>
  <arg name="camera_info" default="/camera/camera_info" doc="mono: their camera_info (unless camera_file)"/>
  <!-- stereo -->
  <arg name="left_image" default="/stereo/left/image_raw" doc="stereo: the left images"/>
  <arg name="left_camera_info" default="/stereo/left/camera_info"
       doc="stereo: the left camera_info (unless left_camera_file)"/>
  <arg name="right_image" default="/stereo/right/image_raw" doc="stereo: the right images"/>
  <arg name="right_camera_info" default="/stereo/right/camera_info"
       doc="stereo: the right camera_info (unless right_camera_file)"/>

  <!-- The settings of the parameter file: empty = the file's value (config/target_detector.yaml says each one's
       unit and default). -->
  <arg name="stereo" default="" doc="true: stereo pairs (left/image, right/image) | false: one camera (image)"/>
  <arg name="rectified" default="" doc="images are rectified: project with P, no distortion (true | false)"/>
  <arg name="camera_file" default="" doc="mono: a camera calibration file (YAML or INI) instead of camera_info"/>
  <arg name="left_camera_file" default="" doc="stereo: a left camera calibration file instead of camera_info"/>
  <arg name="right_camera_file" default="" doc="stereo: a right camera calibration file instead of camera_info"/>
  <arg name="camera_frame" default="" doc="mono: frame of the poses (the file's default: the image's frame_id)"/>
  <arg name="left_camera_frame" default=""
       doc="stereo: frame of the left poses (set both when the channels share one frame_id, as gscam's)"/>
  <arg name="right_camera_frame" default="" doc="stereo: frame of the right poses"/>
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

  <node pkg="handeye_ata" type="target_detector" name="$(arg node_name)" output="$(arg output)">
    <!-- The default target first, the file over it, the given arguments over both (<param> overrides <rosparam>;
         of two <rosparam>, the later one wins). -->
    <rosparam param="target_file" subst_value="true">'$(arg default_target_file)'</rosparam>
    <rosparam command="load" file="$(arg config)"/>
    <param if="$(eval target_file != '')" name="target_file" type="str" value="$(arg target_file)"/>
    <param if="$(eval stereo != '')" name="stereo" type="bool" value="$(arg stereo)"/>
    <param if="$(eval rectified != '')" name="rectified" type="bool" value="$(arg rectified)"/>
    <param if="$(eval camera_file != '')" name="camera_file" type="str" value="$(arg camera_file)"/>
    <param if="$(eval left_camera_file != '')" name="left_camera_file" type="str" value="$(arg left_camera_file)"/>
    <param if="$(eval right_camera_file != '')" name="right_camera_file" type="str" value="$(arg right_camera_file)"/>
    <param if="$(eval camera_frame != '')" name="camera_frame" type="str" value="$(arg camera_frame)"/>
    <param if="$(eval left_camera_frame != '')" name="left_camera_frame" type="str" value="$(arg left_camera_frame)"/>
    <param if="$(eval right_camera_frame != '')" name="right_camera_frame" type="str"
           value="$(arg right_camera_frame)"/>
    <param if="$(eval sync != '')" name="sync" type="str" value="$(arg sync)"/>
    <param if="$(eval sync_queue_size != '')" name="sync_queue_size" type="int" value="$(arg sync_queue_size)"/>
    <param if="$(eval sync_max_interval_s != '')" name="sync_max_interval_s" type="double"
           value="$(arg sync_max_interval_s)"/>
    <param if="$(eval max_rate_hz != '')" name="max_rate_hz" type="double" value="$(arg max_rate_hz)"/>
    <param if="$(eval status_rate_hz != '')" name="status_rate_hz" type="double" value="$(arg status_rate_hz)"/>
    <param if="$(eval image_transport != '')" name="image_transport" type="str" value="$(arg image_transport)"/>
    <param if="$(eval max_rms_px != '')" name="detection/max_rms_px" type="double" value="$(arg max_rms_px)"/>
    <param if="$(eval max_obliquity_deg != '')" name="detection/max_obliquity_deg" type="double"
           value="$(arg max_obliquity_deg)"/>
    <param if="$(eval track != '')" name="detection/track" type="bool" value="$(arg track)"/>
    <param if="$(eval chessboard_quick != '')" name="detection/chessboard_quick" type="bool"
           value="$(arg chessboard_quick)"/>
    <param if="$(eval chessboard_sb != '')" name="detection/chessboard_sb" type="bool" value="$(arg chessboard_sb)"/>
    <param if="$(eval chessboard_sb_accuracy != '')" name="detection/chessboard_sb_accuracy" type="bool"
           value="$(arg chessboard_sb_accuracy)"/>
    <param if="$(eval chessboard_fast_check != '')" name="detection/chessboard_fast_check" type="bool"
           value="$(arg chessboard_fast_check)"/>
    <param if="$(eval subpix_window_px != '')" name="detection/subpix_window_px" type="int"
           value="$(arg subpix_window_px)"/>
    <param if="$(eval chessboard_search_width_px != '')" name="detection/chessboard_search_width_px" type="int"
           value="$(arg chessboard_search_width_px)"/>
    <param if="$(eval min_tags != '')" name="detection/min_tags" type="int" value="$(arg min_tags)"/>
    <param if="$(eval max_hamming != '')" name="detection/max_hamming" type="int" value="$(arg max_hamming)"/>
    <param if="$(eval quad_decimate != '')" name="detection/quad_decimate" type="double" value="$(arg quad_decimate)"/>
    <param if="$(eval quad_sigma != '')" name="detection/quad_sigma" type="double" value="$(arg quad_sigma)"/>
    <param if="$(eval refine_edges != '')" name="detection/refine_edges" type="bool" value="$(arg refine_edges)"/>
    <param if="$(eval decode_sharpening != '')" name="detection/decode_sharpening" type="double"
           value="$(arg decode_sharpening)"/>
    <param if="$(eval threads != '')" name="detection/threads" type="int" value="$(arg threads)"/>
    <param if="$(eval tag_edge_refine != '')" name="detection/tag_edge_refine" type="bool"
           value="$(arg tag_edge_refine)"/>
    <param if="$(eval tag_edge_reach_px != '')" name="detection/tag_edge_reach_px" type="double"
           value="$(arg tag_edge_reach_px)"/>
    <param if="$(eval charuco_min_markers != '')" name="detection/charuco_min_markers" type="int"
           value="$(arg charuco_min_markers)"/>
    <param if="$(eval stereo_check_enabled != '')" name="stereo_check/enabled" type="bool"
           value="$(arg stereo_check_enabled)"/>
    <rosparam if="$(eval stereo_check_left_T_right != '')" param="stereo_check/left_T_right"
              subst_value="true">$(arg stereo_check_left_T_right)</rosparam>
    <param if="$(eval stereo_check_max_rotation_deg != '')" name="stereo_check/max_rotation_deg" type="double"
           value="$(arg stereo_check_max_rotation_deg)"/>
    <param if="$(eval stereo_check_max_translation_m != '')" name="stereo_check/max_translation_m" type="double"
           value="$(arg stereo_check_max_translation_m)"/>
    <remap from="image" to="$(arg image)"/>
    <remap from="camera_info" to="$(arg camera_info)"/>
    <remap from="left/image" to="$(arg left_image)"/>
    <remap from="left/camera_info" to="$(arg left_camera_info)"/>
    <remap from="right/image" to="$(arg right_image)"/>
    <remap from="right/camera_info" to="$(arg right_camera_info)"/>
  </node>
</launch>
