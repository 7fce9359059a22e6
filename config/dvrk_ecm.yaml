# Overlay of config/handeye_calibrator.yaml for an endoscope on the dVRK ECM (loaded by launch/dvrk_ecm.launch,
# whose <arg>s set the topic and frame names). Only the keys that differ from the template are here.

setup: eye_in_hand                # the endoscope rides on the ECM
robot_source: topic               # the ECM's measured Cartesian pose (PoseStamped or TransformStamped by dVRK version)
still_window_s: 0.3               # s; the ECM settles slowly after a move and its video runs at 30 Hz
still_rotation_deg: 0.05          # deg; the endoscope's narrow field of view magnifies small motions
still_translation_mm: 0.2         # mm
auto_min_rotation_deg: 4.0        # deg; the ECM's workspace about the remote centre of motion is small
auto_min_translation_mm: 5.0      # mm
stereo_tolerance_s: 0.01          # s; the two channels of a dVRK video rig are not hardware-synchronised
