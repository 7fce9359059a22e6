# The target as the calibration predicts it against the target as detected, for one image (handeye_overlay).
# Predicted: camera_T_target = (anchor_T_parent(t) * parent_T_camera)^-1 * anchor_T_target (Eq. 30 with the
# result file's target pose), anchor_T_parent from TF at the image stamp; corners projected through the camera.
std_msgs/Header header            # the image's stamp and camera frame
string calibration_file           # the result file the prediction comes from
bool has_prediction               # a calibration, the robot pose at the stamp and a camera model were at hand
bool has_detection                # the target was detected (and accepted) in this image
string problem                    # why has_prediction or has_detection is false ("" when both are true)
uint32 corners                    # corners compared (both true), or predicted (no detection)
float64 rms_px                    # RMS distance between predicted and detected corners (px)
float64 mean_px                   # mean distance (px)
float64 max_px                    # largest distance (px)
float64 rotation_deg              # detected target pose against the predicted one: rotation angle (deg)...
float64 translation_mm            # ...and distance (mm); for a sample's image, the distance of its implied target
                                  # pose from the result's target pose
geometry_msgs/Pose predicted_pose # camera_T_target predicted (when has_prediction)
geometry_msgs/Pose detected_pose  # camera_T_target detected (when has_detection)
