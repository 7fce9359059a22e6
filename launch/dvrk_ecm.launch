<?xml version="1.0"?>
<!-- An endoscope on the dVRK ECM (eye_in_hand, stereo). Start the dVRK console and the stereo video with
     its target detector first; then move the ECM to 10-20 poses (rotate about at least two axes), pausing
     at each, and call /compute_handeye. The ECM pose comes from its measured Cartesian topic, whose name and
     type depend on the dVRK version (both PoseStamped and TransformStamped are accepted):
       dvrk_version:=1  /dvrk/ECM/position_cartesian_current (PoseStamped)
       dvrk_version:=2  /ECM/measured_cp (TransformStamped in 2.0-2.1, PoseStamped from 2.2)
     Overlay: config/dvrk_ecm.yaml (stillness and auto-mode thresholds for the ECM). -->
<launch>
  <arg name="dvrk_version" default="2" doc="1 (dVRK 1.x topic names) | 2 (2.x, CRTK names)"/>
  <arg name="arm" default="ECM" doc="the arm holding the endoscope"/>
  <arg name="rig_name" default="jhu_daVinci" doc="camera rig name: the namespace of the stereo video (/RIG/left, /RIG/right)"/>
  <arg name="robot_base_frame" default="$(arg arm)_base" doc="frame of the arm's base (labels the samples)"/>
  <arg name="robot_effector_frame" default="$(arg arm)" doc="frame of the endoscope tip: the parent of the result"/>
  <arg name="camera_frame" default="$(arg rig_name)_left_optical" doc="left camera optical frame"/>
  <arg name="camera_right_frame" default="$(arg rig_name)_right_optical" doc="right camera optical frame"/>
  <arg name="target_frame" default="target"/>
  <arg name="target_pose_topic" default="/$(arg rig_name)/left/target_pose" doc="target pose in the left camera"/>
  <arg name="target_pose_right_topic" default="/$(arg rig_name)/right/target_pose" doc="target pose in the right camera"/>
  <arg name="camera_right_info_topic" default="/$(arg rig_name)/right/camera_info" doc="rectified right camera_info"/>
  <arg name="mode" default="auto" doc="auto | manual"/>
  <arg name="resume" default="false"/>
  <arg name="samples_file" default=""/>
  <arg name="result_file" default=""/>

  <arg if="$(eval str(dvrk_version) == '1')" name="robot_pose_topic" default="/dvrk/$(arg arm)/position_cartesian_current"/>
  <arg unless="$(eval str(dvrk_version) == '1')" name="robot_pose_topic" default="/$(arg arm)/measured_cp"/>

  <include file="$(find handeye_ata)/launch/calibrate.launch">
    <arg name="setup" value="eye_in_hand"/>
    <arg name="robot_base_frame" value="$(arg robot_base_frame)"/>
    <arg name="robot_effector_frame" value="$(arg robot_effector_frame)"/>
    <arg name="camera_frame" value="$(arg camera_frame)"/>
    <arg name="camera_right_frame" value="$(arg camera_right_frame)"/>
    <arg name="target_frame" value="$(arg target_frame)"/>
    <arg name="robot_source" value="topic"/>
    <arg name="robot_pose_topic" value="$(arg robot_pose_topic)"/>
    <arg name="target_source" value="topic"/>
    <arg name="target_pose_topic" value="$(arg target_pose_topic)"/>
    <arg name="target_pose_right_topic" value="$(arg target_pose_right_topic)"/>
    <arg name="camera_right_info_topic" value="$(arg camera_right_info_topic)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="resume" value="$(arg resume)"/>
    <arg name="samples_file" value="$(arg samples_file)"/>
    <arg name="result_file" value="$(arg result_file)"/>
    <arg name="params_file" value="$(find handeye_ata)/config/dvrk_ecm.yaml"/>
  </include>
</launch>
