# Node parameters of the replay rostest: the same file goes to the live node and to handeye_from_bag.
setup: eye_in_hand
robot_base_frame: base
robot_effector_frame: tool
camera_frame: camera
target_frame: target
robot_source: tf
target_source: topic
target_pose_topic: /target_pose
mode: auto
status_rate_hz: 10.0
