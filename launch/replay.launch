<?xml version="1.0"?>
<!-- Calibrate from a recorded session: plays the bag with its clock (use_sim_time) into the calibration
     node, in auto mode by default. Call /compute_handeye when the bag has played. The same samples come
     out of handeye_from_bag (rosrun handeye_ata handeye_from_bag BAG, with the params option) without a master.
       roslaunch handeye_ata replay.launch bag:=session.bag params_file:=my_setup.yaml -->
<launch>
  <arg name="bag" doc="the bag file"/>
  <arg name="rate" default="1.0" doc="playback rate"/>
  <arg name="delay" default="2.0" doc="seconds to wait after advertising before playing (lets the node subscribe)"/>
  <arg name="mode" default="auto" doc="auto (a sample at each pause) | manual (~take_sample)"/>
  <arg name="params_file" default="" doc="an overlay of config/handeye_calibrator.yaml keys (frames, topics, ...)"/>
  <arg name="samples_file" default="" doc="session samples file; empty = ~/.ros/handeye_ata/samples.yaml"/>
  <arg name="result_file" default="" doc="result file; empty = ~/.ros/handeye_ata/result.yaml"/>

  <param name="/use_sim_time" value="true"/>
  <include file="$(find handeye_ata)/launch/calibrate.launch">
    <arg name="mode" value="$(arg mode)"/>
    <arg name="params_file" value="$(arg params_file)"/>
    <arg name="samples_file" value="$(arg samples_file)"/>
    <arg name="result_file" value="$(arg result_file)"/>
  </include>
  <node name="player" pkg="rosbag" type="play" output="screen"
        args="--clock -d $(arg delay) -r $(arg rate) $(arg bag)"/>
</launch>
