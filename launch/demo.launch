<?xml version="1.0"?>
<!-- The whole calibration pipeline for a stereo endoscope on a robot arm, as `make demo` runs it on the simulated
     dVRK ECM session of scripts/simulate_bag (the defaults are the dVRK 2.x names; it suits a real dVRK whose
     video is raw left/right images too):
       images -> target_detector (stereo) -> handeye_calibrator (auto mode) -> /compute_handeye
     Then play the session (rosbag play with its clock option) and run `handeye_client compute`.
     Parameters: config/target_detector.yaml; config/handeye_calibrator.yaml with params_file (config/dvrk_ecm.yaml)
     on top; config/calibration.yaml for the solver. -->
<launch>
  <arg name="use_sim_time" default="true" doc="true when the data come from a bag played with its clock"/>
  <arg name="target_file" default="$(find handeye_ata)/config/targets/chessboard_9x6_2.5mm.yaml" doc="config/targets/*.yaml"/>
  <arg name="detector_config" default="$(find handeye_ata)/config/target_detector.yaml" doc="target_detector parameter file"/>
  <arg name="left_image" default="/jhu_daVinci/left/image_raw" doc="raw left images (camera_info beside them)"/>
  <arg name="left_camera_info" default="/jhu_daVinci/left/camera_info" doc="the left camera_info"/>
  <arg name="right_image" default="/jhu_daVinci/right/image_raw" doc="raw right images"/>
  <arg name="right_camera_info" default="/jhu_daVinci/right/camera_info" doc="the right camera_info"/>
  <arg name="robot_base_frame" default="ECM_base" doc="the arm's base frame (labels the samples)"/>
  <arg name="robot_effector_frame" default="ECM" doc="the endoscope tip frame: the parent of the result"/>
  <arg name="robot_pose_topic" default="/ECM/measured_cp" doc="PoseStamped or TransformStamped of the tip in the base"/>
  <arg name="camera_frame" default="jhu_daVinci_left_optical" doc="left camera optical frame (the images' frame_id)"/>
  <arg name="camera_right_frame" default="jhu_daVinci_right_optical" doc="right camera optical frame"/>
  <arg name="params_file" default="$(find handeye_ata)/config/dvrk_ecm.yaml" doc="overlay of handeye_calibrator.yaml keys"/>
  <arg name="mode" default="auto" doc="auto (a sample at each pause) | manual (handeye_client take)"/>
  <arg name="samples_file" default="" doc="session samples file; empty = ~/.ros/handeye_ata/samples.yaml"/>
  <arg name="result_file" default="" doc="result file; empty = ~/.ros/handeye_ata/result.yaml"/>
  <arg name="output" default="screen" doc="where the nodes' logs go: screen | log"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>

  <include file="$(find handeye_ata)/launch/target_detector.launch">
    <arg name="node_name" value="target_detector"/>
    <arg name="config" value="$(arg detector_config)"/>
    <arg name="target_file" value="$(arg target_file)"/>
    <arg name="stereo" value="true"/>
    <arg name="left_image" value="$(arg left_image)"/>
    <arg name="left_camera_info" value="$(arg left_camera_info)"/>
    <arg name="right_image" value="$(arg right_image)"/>
    <arg name="right_camera_info" value="$(arg right_camera_info)"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <!-- Raw (unrectified) images: the stereo extrinsic comes from TF left -> right (the stereo calibration), not
       from the right camera_info's projection matrix, which only holds a rectified pair's baseline. The target
       topics are the detector's handeye_ata/TargetDetection messages: their covariances, corners and camera models
       go into the samples. -->
  <include file="$(find handeye_ata)/launch/calibrate.launch">
    <arg name="setup" value="eye_in_hand"/>
    <arg name="robot_base_frame" value="$(arg robot_base_frame)"/>
    <arg name="robot_effector_frame" value="$(arg robot_effector_frame)"/>
    <arg name="camera_frame" value="$(arg camera_frame)"/>
    <arg name="camera_right_frame" value="$(arg camera_right_frame)"/>
    <arg name="robot_source" value="topic"/>
    <arg name="robot_pose_topic" value="$(arg robot_pose_topic)"/>
    <arg name="target_source" value="topic"/>
    <arg name="target_pose_topic" value="/target_detector/left/detection"/>
    <arg name="target_pose_right_topic" value="/target_detector/right/detection"/>
    <arg name="camera_right_info_topic" value=""/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="samples_file" value="$(arg samples_file)"/>
    <arg name="result_file" value="$(arg result_file)"/>
    <arg name="params_file" value="$(arg params_file)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
</launch>
