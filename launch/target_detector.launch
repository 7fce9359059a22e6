<!-- target_detector: pose of a calibration target in camera images (mono, or stereo pairs).
     Every parameter is documented in config/target_detector.yaml, which this file loads first; the args below
     override the usual ones. Examples:
       roslaunch handeye_ata target_detector.launch image:=/camera/image_raw camera_info:=/camera/camera_info
       roslaunch handeye_ata target_detector.launch stereo:=true left_image:=/stereo/left/image_raw \
           left_camera_info:=/stereo/left/camera_info right_image:=/stereo/right/image_raw \
           right_camera_info:=/stereo/right/camera_info
     Outputs: ~target_pose, ~target_pose_with_covariance, ~detection, ~debug_image, ~status (stereo: ~left/...,
     ~right/..., ~stereo_detection). -->
<launch>
  <arg name="node_name" default="target_detector" doc="node name (its topics are ~target_pose, ~detection, ...)"/>
  <arg name="config" default="$(find handeye_ata)/config/target_detector.yaml"
       doc="parameter file (every key documented in config/target_detector.yaml)"/>
  <arg name="target_file" default="$(find handeye_ata)/config/targets/chessboard_9x6.yaml"
       doc="the target (config/targets/*.yaml)"/>
  <arg name="stereo" default="false" doc="true: stereo pairs (left/image, right/image) | false: one camera (image)"/>
  <arg name="rectified" default="false" doc="images are rectified: project with P, no distortion"/>
  <arg name="max_rate_hz" default="0.0" doc="detect at most this often (Hz, by the image stamps); 0 = every image"/>
  <arg name="sync" default="approximate" doc="stereo pairing: approximate | exact (message_filters)"/>
  <arg name="output" default="screen" doc="node log: screen | log"/>
  <!-- mono -->
  <arg name="image" default="/camera/image_raw" doc="mono: the images (image_transport)"/>
  <arg name="camera_info" default="/camera/camera_info" doc="mono: their camera_info (unless camera_file)"/>
  <arg name="camera_file" default=""
       doc="mono: a camera calibration file (YAML or INI) instead of camera_info; empty = camera_info"/>
  <arg name="camera_frame" default="" doc="mono: frame of the poses; empty = the image's frame_id"/>
  <!-- stereo -->
  <arg name="left_image" default="/stereo/left/image_raw" doc="stereo: the left images"/>
  <arg name="left_camera_info" default="/stereo/left/camera_info"
       doc="stereo: the left camera_info (unless left_camera_file)"/>
  <arg name="left_camera_file" default=""
       doc="stereo: a left camera calibration file instead of camera_info; empty = camera_info"/>
  <arg name="left_camera_frame" default=""
       doc="stereo: frame of the left poses; empty = the image's frame_id (set both when the channels share one, as gscam's)"/>
  <arg name="right_image" default="/stereo/right/image_raw" doc="stereo: the right images"/>
  <arg name="right_camera_info" default="/stereo/right/camera_info"
       doc="stereo: the right camera_info (unless right_camera_file)"/>
  <arg name="right_camera_file" default=""
       doc="stereo: a right camera calibration file instead of camera_info; empty = camera_info"/>
  <arg name="right_camera_frame" default="" doc="stereo: frame of the right poses; empty = the image's frame_id"/>

  <node pkg="handeye_ata" type="target_detector" name="$(arg node_name)" output="$(arg output)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="target_file" value="$(arg target_file)"/>
    <param name="stereo" value="$(arg stereo)"/>
    <param name="rectified" value="$(arg rectified)"/>
    <param name="max_rate_hz" value="$(arg max_rate_hz)"/>
    <param name="sync" value="$(arg sync)"/>
    <param name="camera_file" value="$(arg camera_file)"/>
    <param name="left_camera_file" value="$(arg left_camera_file)"/>
    <param name="right_camera_file" value="$(arg right_camera_file)"/>
    <param name="camera_frame" type="str" value="$(arg camera_frame)"/>
    <param name="left_camera_frame" type="str" value="$(arg left_camera_frame)"/>
    <param name="right_camera_frame" type="str" value="$(arg right_camera_frame)"/>
    <remap from="image" to="$(arg image)"/>
    <remap from="camera_info" to="$(arg camera_info)"/>
    <remap from="left/image" to="$(arg left_image)"/>
    <remap from="left/camera_info" to="$(arg left_camera_info)"/>
    <remap from="right/image" to="$(arg right_image)"/>
    <remap from="right/camera_info" to="$(arg right_camera_info)"/>
  </node>
</launch>
