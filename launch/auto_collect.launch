<?xml version="1.0"?>
<!-- auto_collect beside a running calibrator (demo_auto.launch, or dvrk_ecm.launch with next_pose.workspace set): it
     moves a CRTK arm (dVRK 2.x: ARM/move_jp, measured_js, operating_state) through the next-best poses once its
     ~start service is called, never before; ~stop halts it. Parameters: config/auto_collect.yaml (the simulated
     ECM's joint limits: on a real arm give a file with the limits of its taught workspace). -->
<launch>
  <arg name="arm" default="/ECM" doc="namespace of the arm's CRTK topics"/>
  <arg name="params_file" default="$(find handeye_ata)/config/auto_collect.yaml" doc="joint limits, steps, timeouts"/>
  <arg name="pose_budget" default="20" doc="most samples to take"/>
  <arg name="move_timeout_s" default="20.0" doc="s; a move_jp not complete by then stops the collection"/>
  <arg name="output" default="screen" doc="where the node's log goes: screen | log"/>

  <node name="auto_collect" pkg="handeye_ata" type="auto_collect" output="$(arg output)">
    <rosparam command="load" file="$(arg params_file)"/>
    <param name="arm" value="$(arg arm)"/>
    <param name="pose_budget" value="$(arg pose_budget)"/>
    <param name="move_timeout_s" value="$(arg move_timeout_s)"/>
  </node>
</launch>
