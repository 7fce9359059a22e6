# Parameters of handeye_overlay (loaded by launch/view.launch): the camera image with the target corners the
# calibration predicts (Eq. 30) drawn over the detected ones, and the reprojection error. Every key is optional
# but calibration_file; the value shown is the default.
#
# Topics: in  image (sensor_msgs/Image, image_transport), detection (handeye_ata/TargetDetection of
#             target_detector, same stamps as the images), camera_info (sensor_msgs/CameraInfo), TF
#         out ~overlay (sensor_msgs/Image bgr8: detected corners green circles, predicted red crosses, a red line
#             between them, the figures as text), ~reprojection (handeye_ata/ReprojectionError, one per image),
#             TF anchor -> predicted_target_frame (static) and camera -> detected_target_frame (at each image)

calibration_file: ""               # a handeye_ata result file (with its `target` pose); required. Reloaded when it changes
reload_period_s: 1.0               # s (wall time); how often the file's modification time is checked
target_file: ""                    # config/targets/*.yaml: predicted corners are also drawn when the target is not detected
camera_file: ""                    # camera calibration file (YAML or INI) instead of the camera_info topic
camera_frame: ""                   # the images' optical frame; "" = their frame_id (a leading '/' dropped). Set it when
                                   # both cameras of a rig publish one frame_id (gscam's "/decklink_frame")
rectified: false                   # images are rectified (as target_detector's rectified)
robot_base_frame: ""               # "" = from the result file (its target frame for eye_in_hand, parent for eye_on_base)
robot_effector_frame: ""           # "" = from the result file (its parent frame for eye_in_hand, target frame for eye_on_base)
tf_wait_s: 0.5                     # s (wall time); how long an image waits for the robot pose at its stamp in TF
queue_size: 10                     # message_filters queue of the image / detection pairing (exact stamps)
predicted_target_frame: target_predicted  # TF frame of the target the calibration implies ("" = not published)
detected_target_frame: target_detected    # TF frame of the detected target, child of the camera ("" = not published)
