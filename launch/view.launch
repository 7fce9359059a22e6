<?xml version="1.0"?>
<!-- See whether a calibration is right: rviz with the TF tree (robot base, effector, left and right camera, the
     target as detected and as the calibration predicts it) and both camera images with the target corners the
     calibration predicts (Eq. 30, red crosses) drawn over the detected ones (green circles).
       roslaunch handeye_ata view.launch calibration_file:=.ws/demo/run/result.yaml bag:=.ws/demo/ecm_session.bag
     Without bag:=, it shows the live system (start the robot, the cameras and, with detector:=false, your own
     target_detector). The defaults are the dVRK 2.x names of launch/demo.launch.
     Parameters: config/handeye_overlay.yaml, config/target_detector.yaml. -->
<launch>
  <arg name="calibration_file" doc="the handeye_ata result file to check"/>
  <arg name="bag" default="" doc="a session to play (in a loop, with its clock); empty = live data"/>
  <arg name="bag_rate" default="1.0" doc="playback rate"/>
  <arg name="rviz" default="true" doc="start rviz"/>
  <arg name="rviz_config" default="$(find handeye_ata)/rviz/handeye.rviz" doc="the rviz configuration"/>
  <arg name="detector" default="true" doc="run target_detector (stereo) on the images"/>
  <arg name="publish_calibration" default="true" doc="publish the calibration's static TF (handeye_publisher)"/>
  <arg name="publish_right" default="false"
       doc="also publish a stereo result's right camera TF (false: the stereo calibration's TF left -> right holds it)"/>
  <arg name="target_file" default="$(find handeye_ata)/config/targets/chessboard_9x6_2.5mm.yaml" doc="config/targets/*.yaml"/>
  <arg name="left_image" default="/jhu_daVinci/left/image_raw" doc="the left images"/>
  <arg name="left_camera_info" default="/jhu_daVinci/left/camera_info" doc="the left camera_info"/>
  <arg name="right_image" default="/jhu_daVinci/right/image_raw" doc="the right images"/>
  <arg name="right_camera_info" default="/jhu_daVinci/right/camera_info" doc="the right camera_info"/>
  <arg name="left_camera_frame" default="" doc="the left images' optical frame; empty = their frame_id (set both when
       the channels share one frame_id, as gscam's /decklink_frame: the names of the calibration's cameras)"/>
  <arg name="right_camera_frame" default="" doc="the right images' optical frame; empty = their frame_id"/>
  <arg name="output" default="screen" doc="node logs: screen | log"/>
  <arg name="use_sim_time" default="$(eval bag != '')" doc="follow /clock (true when bag:= is given)"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>

  <include if="$(arg detector)" file="$(find handeye_ata)/launch/target_detector.launch">
    <arg name="node_name" value="target_detector"/>
    <arg name="target_file" value="$(arg target_file)"/>
    <arg name="stereo" value="true"/>
    <arg name="left_image" value="$(arg left_image)"/>
    <arg name="left_camera_info" value="$(arg left_camera_info)"/>
    <arg name="right_image" value="$(arg right_image)"/>
    <arg name="right_camera_info" value="$(arg right_camera_info)"/>
    <arg name="left_camera_frame" value="$(arg left_camera_frame)"/>
    <arg name="right_camera_frame" value="$(arg right_camera_frame)"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <node if="$(arg publish_calibration)" name="handeye_publisher" pkg="handeye_ata" type="handeye_publisher"
        output="$(arg output)">
    <rosparam command="load" file="$(find handeye_ata)/config/handeye_publisher.yaml"/>
    <param name="calibration_file" type="str" value="$(arg calibration_file)"/>
    <param name="publish_right" value="$(arg publish_right)"/>
  </node>

  <!-- One overlay per camera; the right one reaches the calibrated (left) camera through the stereo TF. -->
  <node name="handeye_overlay_left" pkg="handeye_ata" type="handeye_overlay" output="$(arg output)">
    <rosparam command="load" file="$(find handeye_ata)/config/handeye_overlay.yaml"/>
    <param name="calibration_file" type="str" value="$(arg calibration_file)"/>
    <param name="target_file" type="str" value="$(arg target_file)"/>
    <param name="camera_frame" type="str" value="$(arg left_camera_frame)"/>
    <remap from="image" to="$(arg left_image)"/>
    <remap from="camera_info" to="$(arg left_camera_info)"/>
    <remap from="detection" to="/target_detector/left/detection"/>
  </node>
  <node name="handeye_overlay_right" pkg="handeye_ata" type="handeye_overlay" output="$(arg output)">
    <rosparam command="load" file="$(find handeye_ata)/config/handeye_overlay.yaml"/>
    <param name="calibration_file" type="str" value="$(arg calibration_file)"/>
    <param name="target_file" type="str" value="$(arg target_file)"/>
    <param name="predicted_target_frame" value=""/>
    <param name="detected_target_frame" value="target_detected_right"/>
    <param name="camera_frame" type="str" value="$(arg right_camera_frame)"/>
    <remap from="image" to="$(arg right_image)"/>
    <remap from="camera_info" to="$(arg right_camera_info)"/>
    <remap from="detection" to="/target_detector/right/detection"/>
  </node>

  <node if="$(eval bag != '')" name="player" pkg="rosbag" type="play" output="$(arg output)"
        args="--clock --loop -q -d 2 -r $(arg bag_rate) $(arg bag)"/>
  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(arg rviz_config)" output="$(arg output)"/>
</launch>
