<?xml version="1.0"?>
<!-- Guided, automatic calibration of the simulated dVRK ECM (what `make demo-auto` runs): crtk_arm_sim (the ECM of a
     simulate_bag profile with CRTK topics and rendered stereo images), the pipeline of demo.launch (target_detector,
     handeye_calibrator in manual mode with the next-best pose on) and auto_collect, which moves the arm through the
     suggested poses once its ~start service is called, until the 1-sigma goal or the pose budget.
     Parameters: config/demo_auto.yaml (calibrator), config/auto_collect.yaml. -->
<launch>
  <arg name="profile" default="ecm" doc="simulation profile (config/simulation/*.yaml with robot.model ecm)"/>
  <arg name="seed" default="1" doc="random seed of the simulated arm's errors and images"/>
  <arg name="sim_args" default="" doc="more crtk_arm_sim arguments (--set KEY=VALUE, --stall-moves N ...)"/>
  <arg name="pose_budget" default="20" doc="most samples auto_collect takes"/>
  <arg name="move_timeout_s" default="20.0" doc="s; a move_jp not complete by then stops the collection"/>
  <arg name="params_file" default="$(find handeye_ata)/config/demo_auto.yaml" doc="calibrator overlay"/>
  <arg name="samples_file" default="" doc="session samples file; empty = ~/.ros/handeye_ata/samples.yaml"/>
  <arg name="result_file" default="" doc="result file; empty = ~/.ros/handeye_ata/result.yaml"/>
  <arg name="output" default="screen" doc="where the nodes' logs go: screen | log"/>

  <node name="crtk_arm_sim" pkg="handeye_ata" type="crtk_arm_sim" output="$(arg output)" required="true"
        args="--profile $(arg profile) --seed $(arg seed) $(arg sim_args)"/>

  <include file="$(find handeye_ata)/launch/demo.launch">
    <arg name="use_sim_time" value="false"/>
    <arg name="mode" value="manual"/>
    <arg name="params_file" value="$(arg params_file)"/>
    <arg name="samples_file" value="$(arg samples_file)"/>
    <arg name="result_file" value="$(arg result_file)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <group ns="handeye_calibrator/next_pose">
    <param name="target_file" value="$(find handeye_ata)/config/targets/chessboard_9x6_2.5mm.yaml"/>
    <param name="camera_file" value="$(find handeye_ata)/config/simulation/endoscope_left.yaml"/>
    <param name="camera_right_file" value="$(find handeye_ata)/config/simulation/endoscope_right.yaml"/>
  </group>

  <include file="$(find handeye_ata)/launch/auto_collect.launch">
    <arg name="pose_budget" value="$(arg pose_budget)"/>
    <arg name="move_timeout_s" value="$(arg move_timeout_s)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
</launch>
