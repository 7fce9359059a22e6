<?xml version="1.0"?>
<!-- Calibrate any arm: start next to your robot and target detector, move the robot, then
     `rosservice call /compute_handeye "{}"` (or `rosrun handeye_ata handeye_client compute`, or gui:=true).
     Parameters: config/handeye_calibrator.yaml (every key documented) and config/calibration.yaml (solver);
     the args below set the usual ones, params_file adds your own overlay.
     easy_handeye's calibrate.launch vocabulary is understood: eye_on_hand, tracking_base_frame,
     tracking_marker_frame, namespace_prefix, freehand_robot_movement, start_sampling_gui are aliases; its MoveIt
     and rviz arguments are refused with the reason (this package does not move the robot: see view.launch for rviz).
     An argument given twice under two names that disagree is refused, never silently dropped. -->
<launch>
  <arg name="node_name" default=""
       doc="node name (its services are ~take_sample etc.); empty = handeye_calibrator, or PREFIX_eye_on_hand (or _eye_on_base) with namespace_prefix"/>
  <arg name="setup" default="" doc="eye_in_hand | eye_on_base; empty = eye_on_hand's, else eye_in_hand"/>
  <arg name="robot_base_frame" default="base" doc="robot base frame"/>
  <arg name="robot_effector_frame" default="tool" doc="end-effector frame"/>
  <arg name="camera_frame" default=""
       doc="(left) camera optical frame: the child of the result; empty = tracking_base_frame's, else camera"/>
  <arg name="camera_right_frame" default="" doc="right camera optical frame; empty = mono"/>
  <arg name="target_frame" default="" doc="target frame; empty = tracking_marker_frame's, else target"/>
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
  <arg name="compute_service" default=""
       doc="the compute service's name (absolute, relative or ~private); empty = /compute_handeye, or ~compute_handeye with namespace_prefix"/>
  <arg name="gui" default=""
       doc="true: start rqt_handeye on this node (the session's GUI); empty = start_sampling_gui's"/>
  <arg name="output" default="screen" doc="where the nodes' logs go: screen | log"/>

  <!-- easy_handeye's names (its calibrate.launch) -->
  <arg name="eye_on_hand" default="" doc="easy_handeye: true = setup eye_in_hand, false = eye_on_base"/>
  <arg name="tracking_base_frame" default="" doc="easy_handeye: the camera frame (= camera_frame)"/>
  <arg name="tracking_marker_frame" default="" doc="easy_handeye: the target frame (= target_frame)"/>
  <arg name="namespace_prefix" default=""
       doc="easy_handeye: name the node PREFIX_eye_on_hand (or _eye_on_base), its services and compute service under it"/>
  <arg name="start_sampling_gui" default="" doc="easy_handeye: true = gui:=true"/>
  <arg name="freehand_robot_movement" default=""
       doc="easy_handeye: true (the robot is moved by hand or by its own program) is the only mode here"/>
  <arg name="move_group_namespace" default=""
       doc="easy_handeye's MoveIt motion: refused (this package does not move the robot)"/>
  <arg name="move_group" default="" doc="easy_handeye's MoveIt motion: refused"/>
  <arg name="translation_delta_meters" default="" doc="easy_handeye's MoveIt motion: refused"/>
  <arg name="rotation_delta_degrees" default="" doc="easy_handeye's MoveIt motion: refused"/>
  <arg name="robot_velocity_scaling" default="" doc="easy_handeye's MoveIt motion: refused"/>
  <arg name="robot_acceleration_scaling" default="" doc="easy_handeye's MoveIt motion: refused"/>
  <arg name="publish_dummy" default=""
       doc="easy_handeye: false only (the node publishes the calibration's TF once computed, no placeholder before)"/>
  <arg name="start_rviz" default="" doc="easy_handeye: false only (rviz: view.launch, once calibrated)"/>
  <arg name="rviz_config_file" default="" doc="easy_handeye: refused (rviz: view.launch and rviz/handeye.rviz)"/>
  <arg name="rqt_perspective_file" default="" doc="easy_handeye: refused (the GUI is rqt_handeye: gui:=true)"/>

  <!-- Refusals and the names resolved: a refusal stops roslaunch with "Invalid <arg> tag: 'the reason'". -->
  <arg name="_check_eye_on_hand" value="$(eval str(eye_on_hand).lower() in ('', 'true', 'false') or
       dict()['eye_on_hand:=' + str(eye_on_hand) + ' must be true or false'])"/>
  <arg name="_setup"
       value="$(eval setup or ('eye_on_base' if str(eye_on_hand).lower() == 'false' else 'eye_in_hand'))"/>
  <arg name="_check_setup" value="$(eval str(eye_on_hand) == '' or setup == '' or
       (setup == 'eye_in_hand') == (str(eye_on_hand).lower() == 'true') or
       dict()['setup:=' + setup + ' and eye_on_hand:=' + str(eye_on_hand).lower() + ' disagree: give one of them'])"/>
  <arg name="_camera_frame" value="$(eval camera_frame or tracking_base_frame or 'camera')"/>
  <arg name="_check_camera_frame" value="$(eval not camera_frame or not tracking_base_frame or
       camera_frame == tracking_base_frame or dict()['camera_frame:=' + camera_frame +
       ' and tracking_base_frame:=' + tracking_base_frame + ' disagree (they are one frame): give one of them'])"/>
  <arg name="_target_frame" value="$(eval target_frame or tracking_marker_frame or 'target')"/>
  <arg name="_check_target_frame" value="$(eval not target_frame or not tracking_marker_frame or
       target_frame == tracking_marker_frame or dict()['target_frame:=' + target_frame +
       ' and tracking_marker_frame:=' + tracking_marker_frame + ' disagree (they are one frame): give one of them'])"/>
  <arg name="_gui" value="$(eval (str(gui) or str(start_sampling_gui) or 'false').lower())"/>
  <arg name="_check_gui" value="$(eval str(_gui).lower() in ('true', 'false') and (str(gui) == '' or
       str(start_sampling_gui) == '' or str(gui).lower() == str(start_sampling_gui).lower()) or
       dict()['gui:=' + str(gui).lower() + ' and start_sampling_gui:=' + str(start_sampling_gui).lower() +
       ': give one, true or false'])"/>
  <arg name="_check_freehand" value="$(eval str(freehand_robot_movement).lower() in ('', 'true') or
       dict()['freehand_robot_movement:=' + str(freehand_robot_movement) + ': this package does not move the robot '
       '(easy_handeye moves it with MoveIt); move it yourself or with its own program, and pause at each pose'])"/>
  <arg name="_check_moveit" value="$(eval (str(move_group_namespace) + str(move_group) + str(translation_delta_meters) +
       str(rotation_delta_degrees) + str(robot_velocity_scaling) + str(robot_acceleration_scaling)) == '' or
       dict()['move_group_namespace, move_group, translation_delta_meters, rotation_delta_degrees, '
       'robot_velocity_scaling and robot_acceleration_scaling are easy_handeye MoveIt motion settings: this package '
       'does not move the robot'])"/>
  <arg name="_check_dummy" value="$(eval str(publish_dummy).lower() in ('', 'false') or
       dict()['publish_dummy:=' + str(publish_dummy) + ': the node publishes no placeholder TF; the calibration is '
       'published when computed (a placeholder would be a second parent of the camera frame)'])"/>
  <arg name="_check_rviz" value="$(eval str(start_rviz).lower() in ('', 'false') and str(rviz_config_file) == '' or
       dict()['start_rviz and rviz_config_file: rviz is not started here; once calibrated, roslaunch handeye_ata '
       'view.launch calibration_file:=RESULT shows it (rviz/handeye.rviz)'])"/>
  <arg name="_check_perspective" value="$(eval str(rqt_perspective_file) == '' or
       dict()['rqt_perspective_file: the GUI is rqt_handeye (gui:=true), which takes no perspective file'])"/>
  <arg name="_node_name" value="$(eval node_name or (namespace_prefix and namespace_prefix +
       ('_eye_on_hand' if _setup == 'eye_in_hand' else '_eye_on_base')) or 'handeye_calibrator')"/>
  <arg name="_compute_service" value="$(eval compute_service or
       ('~compute_handeye' if namespace_prefix else '/compute_handeye'))"/>

  <node name="$(arg _node_name)" pkg="handeye_ata" type="handeye_calibrator" output="$(arg output)">
    <rosparam command="load" file="$(find handeye_ata)/config/handeye_calibrator.yaml"/>
    <param name="setup" value="$(arg _setup)"/>
    <param name="robot_base_frame" value="$(arg robot_base_frame)"/>
    <param name="robot_effector_frame" value="$(arg robot_effector_frame)"/>
    <param name="camera_frame" value="$(arg _camera_frame)"/>
    <param name="camera_right_frame" type="str" value="$(arg camera_right_frame)"/>
    <param name="target_frame" value="$(arg _target_frame)"/>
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
    <param name="compute_service" type="str" value="$(arg _compute_service)"/>
    <rosparam if="$(eval params_file != '')" command="load" file="$(arg params_file)"/>
  </node>
  <!-- The GUI follows the node by its name, resolved in this same namespace. -->
  <node if="$(arg _gui)" name="$(anon rqt_handeye)" pkg="handeye_ata" type="rqt_handeye" output="$(arg output)"
        args="--node $(arg _node_name)"/>
</launch>
