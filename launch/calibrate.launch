<?xml version="1.0"?>
<!-- Calibrate any arm: start next to your robot and target detector, move the robot, then
     `rosservice call /compute_handeye "{}"` (or `rosrun handeye_ata handeye_client compute`).
     Parameters: config/handeye_calibrator.yaml (every key documented) and config/calibration.yaml (solver);
     the args below set the usual ones, params_file adds your own overlay. -->
<launch>
  <arg name="node_name" default="handeye_calibrator" doc="node name (its services are ~take_sample etc.)"/>
  <arg name="setup" default="eye_in_hand" doc="eye_in_hand | eye_on_base"/>
  <arg name="robot_base_frame" default="base" doc="robot base frame"/>
  <arg name="robot_effector_frame" default="tool" doc="end-effector frame"/>
  <arg name="camera_frame" default="camera" doc="(left) camera optical frame: the child of the result"/>
  <arg name="camera_right_frame" default="" doc="right camera optical frame; empty = mono"/>
  <arg name="target_frame" default="target" doc="target frame"/>
  <arg name="robot_source" default="tf" doc="tf | topic"/>
  <arg name="robot_pose_topic" default="robot_pose" doc="PoseStamped or TransformStamped, when robot_source is topic"/>
  <arg name="target_source" default="topic" doc="topic | tf (camera_frame -> target_frame, e.g. aruco_ros)"/>
  <arg name="target_pose_topic" default="target_pose" doc="target pose in the (left) camera"/>
  <arg name="target_pose_right_topic" default="" doc="target pose in the right camera; empty = mono"/>
  <arg name="transform_target_poses" default="false"
       doc="a target pose in another frame than its camera's: false = rejected, true = transformed through TF"/>
  <arg name="check_robot_pose_frame" default="true" doc="warn while robot pose messages are not in robot_base_frame"/>
  <arg name="camera_info_topic" default="" doc="stereo: left camera_info (with the right one: the stereo extrinsic)"/>
  <arg name="camera_right_info_topic" default="" doc="stereo: right camera_info (its R and P)"/>
  <arg name="mode" default="manual" doc="manual (~take_sample) | auto"/>
  <arg name="resume" default="false" doc="reload samples_file at start-up"/>
  <arg name="samples_file" default="" doc="session samples file; empty = ~/.ros/handeye_ata/samples.yaml"/>
  <arg name="result_file" default="" doc="result file; empty = ~/.ros/handeye_ata/result.yaml"/>
  <arg name="solver_config" default="$(find handeye_ata)/config/calibration.yaml" doc="solver settings file"/>
  <arg name="params_file" default="" doc="an overlay of config/handeye_calibrator.yaml keys, loaded last"/>
  <arg name="output" default="screen"/>

  <node name="$(arg node_name)" pkg="handeye_ata" type="handeye_calibrator" output="$(arg output)">
    <rosparam command="load" file="$(find handeye_ata)/config/handeye_calibrator.yaml"/>
    <param name="setup" value="$(arg setup)"/>
    <param name="robot_base_frame" value="$(arg robot_base_frame)"/>
    <param name="robot_effector_frame" value="$(arg robot_effector_frame)"/>
    <param name="camera_frame" value="$(arg camera_frame)"/>
    <param name="camera_right_frame" type="str" value="$(arg camera_right_frame)"/>
    <param name="target_frame" value="$(arg target_frame)"/>
    <param name="robot_source" value="$(arg robot_source)"/>
    <param name="robot_pose_topic" value="$(arg robot_pose_topic)"/>
    <param name="target_source" value="$(arg target_source)"/>
    <param name="target_pose_topic" value="$(arg target_pose_topic)"/>
    <param name="target_pose_right_topic" type="str" value="$(arg target_pose_right_topic)"/>
    <param name="transform_target_poses" value="$(arg transform_target_poses)"/>
    <param name="check_robot_pose_frame" value="$(arg check_robot_pose_frame)"/>
    <param name="camera_info_topic" type="str" value="$(arg camera_info_topic)"/>
    <param name="camera_right_info_topic" type="str" value="$(arg camera_right_info_topic)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="resume" value="$(arg resume)"/>
    <param name="samples_file" type="str" value="$(arg samples_file)"/>
    <param name="result_file" type="str" value="$(arg result_file)"/>
    <param name="solver_config" type="str" value="$(arg solver_config)"/>
    <rosparam if="$(eval params_file != '')" command="load" file="$(arg params_file)"/>
  </node>
</launch>
