# Parameters of the deployment node (handeye_publisher), loaded by launch/publish.launch.
# Every key except calibration_file is optional; the value shown is the default.

calibration_file: ""              # required: a handeye_ata result file or an easy_handeye calibration YAML (~/ expanded)
parent_frame: ""                  # overrides the file's parent frame (robot_effector or robot_base); empty = the file's
child_frame: ""                   # overrides the file's child (camera) frame; empty = the file's
