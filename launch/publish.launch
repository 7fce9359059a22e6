<?xml version="1.0"?>
<!-- Publish a calibration as a static TF, every day after calibrating:
       roslaunch handeye_ata publish.launch calibration_file:=~/.ros/handeye_ata/result.yaml
     Reads handeye_ata result files, easy_handeye calibration YAMLs (both layouts) and easy_handeye2 .calib files.
     A drop-in for easy_handeye's publish.launch, with its arguments and their meaning:
       roslaunch handeye_ata publish.launch eye_on_hand:=true namespace_prefix:=my_eh
     reads ~/.ros/easy_handeye/my_eh_eye_on_hand.yaml (node my_eh_eye_on_hand_publisher) and publishes what
     easy_handeye's publish.py publishes. Parameters: config/handeye_publisher.yaml. -->
<launch>
  <arg name="calibration_file" default=""
       doc="a handeye_ata result, easy_handeye YAML or easy_handeye2 .calib (~/ expanded); empty = easy_handeye's ~/.ros/easy_handeye/PREFIX_eye_on_hand.yaml (or _eye_on_base.yaml), with eye_on_hand"/>
  <arg name="parent_frame" default="" doc="override the file's parent frame"/>
  <arg name="child_frame" default="" doc="override the file's child (camera) frame"/>
  <arg name="publish_right" default="true"
       doc="a stereo result: also publish its right camera (false when another node publishes the extrinsic)"/>
  <arg name="node_name" default=""
       doc="node name; empty = handeye_publisher, or PREFIX_eye_on_hand_publisher (or _eye_on_base_publisher) with eye_on_hand"/>

  <!-- easy_handeye's names (its publish.launch) -->
  <arg name="eye_on_hand" default=""
       doc="easy_handeye: true (camera on the effector) | false (camera fixed): names the default calibration_file (and the node); the file must be of that kind"/>
  <arg name="namespace_prefix" default="easy_handeye"
       doc="easy_handeye: the prefix of the calibration's name, with eye_on_hand"/>
  <arg name="robot_effector_frame" default=""
       doc="easy_handeye: the parent frame instead of the file's (eye-on-hand files only)"/>
  <arg name="robot_base_frame" default=""
       doc="easy_handeye: the parent frame instead of the file's (eye-on-base files only)"/>
  <arg name="tracking_base_frame" default=""
       doc="easy_handeye: the camera frame instead of the file's (= child_frame)"/>
  <arg name="inverse" default="false"
       doc="true: publish the inverse, camera -> parent frame (easy_handeye's meaning until 2019; its publish.py still reads it but has ignored it since, in every release)"/>

  <arg name="_check_eye_on_hand" value="$(eval str(eye_on_hand).lower() in ('', 'true', 'false') or
       dict()['eye_on_hand:=' + str(eye_on_hand) + ' must be true or false'])"/>
  <arg name="_easy" value="$(eval str(eye_on_hand) != '')"/>
  <arg name="_namespace" value="$(eval namespace_prefix + ('_eye_on_hand' if str(eye_on_hand).lower() == 'true'
       else '_eye_on_base'))"/>
  <arg name="_check_robot_frames" value="$(eval str(robot_effector_frame) == '' or str(robot_base_frame) == '' or
       dict()['robot_effector_frame and robot_base_frame: give the one of the calibration (eye-on-hand: the effector, '
       'eye-on-base: the base)'])"/>
  <arg name="_check_eye_on_hand_frame" value="$(eval not (str(eye_on_hand).lower() == 'false' and robot_effector_frame
       or str(eye_on_hand).lower() == 'true' and robot_base_frame) or
       dict()['eye_on_hand:=' + str(eye_on_hand).lower() + ' with ' + ('robot_effector_frame' if robot_effector_frame
       else 'robot_base_frame') + ': the parent of an eye-on-' + ('base' if robot_effector_frame else 'hand') +
       ' calibration is the robot ' + ('base' if robot_effector_frame else 'effector')])"/>
  <arg name="_check_parent" value="$(eval str(parent_frame) == '' or str(robot_effector_frame) + str(robot_base_frame) == '' or
       str(parent_frame) == str(robot_effector_frame) + str(robot_base_frame) or dict()['parent_frame:=' +
       str(parent_frame) + ' and ' + ('robot_effector_frame' if robot_effector_frame else 'robot_base_frame') + ':=' +
       str(robot_effector_frame) + str(robot_base_frame) +
       ' disagree: give one of them'])"/>
  <arg name="_check_child" value="$(eval str(child_frame) == '' or str(tracking_base_frame) == '' or
       str(child_frame) == str(tracking_base_frame) or dict()['child_frame:=' + str(child_frame) +
       ' and tracking_base_frame:=' + str(tracking_base_frame) + ' disagree: give one of them'])"/>
  <node name="$(eval node_name or (_namespace + '_publisher' if _easy else 'handeye_publisher'))" pkg="handeye_ata"
        type="handeye_publisher" output="screen" required="true">
    <rosparam command="load" file="$(find handeye_ata)/config/handeye_publisher.yaml"/>
    <param name="calibration_file" type="str"
           value="$(eval calibration_file or (_easy and '~/.ros/easy_handeye/' + _namespace + '.yaml') or '')"/>
    <param name="parent_frame" type="str" value="$(eval str(parent_frame) or str(robot_effector_frame) +
           str(robot_base_frame))"/>
    <param name="child_frame" type="str" value="$(eval str(child_frame) or str(tracking_base_frame))"/>
    <!-- The kind of calibration the file must hold: eye_on_hand's, or the one a robot frame override names. -->
    <param name="expected_setup" type="str" value="$(eval ('eye_in_hand' if str(eye_on_hand).lower() == 'true' else
           'eye_on_base') if str(eye_on_hand) != '' else ('eye_in_hand' if robot_effector_frame else 'eye_on_base' if
           robot_base_frame else ''))"/>
    <param name="inverse" value="$(arg inverse)"/>
    <param name="publish_right" value="$(arg publish_right)"/>
  </node>
</launch>
