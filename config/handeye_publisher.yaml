# Parameters of the deployment node (handeye_publisher), loaded by launch/publish.launch.
# Every key except calibration_file is optional; the value shown is the default.

calibration_file: ""              # required: a handeye_ata result file, an easy_handeye calibration YAML or an
                                  # easy_handeye2 .calib file (~/ expanded)
parent_frame: ""                  # overrides the file's parent frame (robot_effector or robot_base); empty = the file's
child_frame: ""                   # overrides the file's child (camera) frame; empty = the file's
publish_right: true               # a stereo result: also publish parent -> its right camera; false when another node
                                  # publishes the stereo extrinsic camera -> camera_right (a frame has one parent in TF)
expected_setup: ""                # eye_in_hand | eye_on_base: refuse a file of the other kind; empty = any
inverse: false                    # true: publish the inverse, child (camera) -> parent (easy_handeye's inverse)
