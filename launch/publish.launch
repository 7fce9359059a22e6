<?xml version="1.0"?>
<!-- Publish a calibration as a static TF, every day after calibrating:
       roslaunch handeye_ata publish.launch calibration_file:=~/.ros/handeye_ata/result.yaml
     Reads handeye_ata result files and easy_handeye calibration YAMLs (both layouts).
     Parameters: config/handeye_publisher.yaml. -->
<launch>
  <arg name="calibration_file" doc="a handeye_ata result file or an easy_handeye calibration YAML"/>
  <arg name="parent_frame" default="" doc="override the file's parent frame"/>
  <arg name="child_frame" default="" doc="override the file's child (camera) frame"/>
  <arg name="node_name" default="handeye_publisher"/>

  <node name="$(arg node_name)" pkg="handeye_ata" type="handeye_publisher" output="screen" required="true">
    <rosparam command="load" file="$(find handeye_ata)/config/handeye_publisher.yaml"/>
    <param name="calibration_file" type="str" value="$(arg calibration_file)"/>
    <param name="parent_frame" type="str" value="$(arg parent_frame)"/>
    <param name="child_frame" type="str" value="$(arg child_frame)"/>
  </node>
</launch>
