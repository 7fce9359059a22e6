# One synchronised stereo pair's detections and their consistency check (target_detector, stereo: true).
# Consistent: left.pose == left_T_right * right.pose within stereo_check's limits (config/target_detector.yaml).
std_msgs/Header header              # the left image's header
TargetDetection left
TargetDetection right
bool ok                             # both detections ok and, when checked, consistent
string reason                       # why not ok ("" when ok)
bool checked                        # the consistency check ran (stereo_check.enabled and both poses found)
float64 rotation_difference_deg     # rotation between left.pose and left_T_right * right.pose (deg)
float64 translation_difference_m    # translation between them (m)
