# One detection of the calibration target in one camera image (target_detector node).
# pose = camera_T_target: the pose of the target frame (README, "Target detection") in the camera optical frame
# header.frame_id, metres; orientation quaternion (x, y, z, w).
std_msgs/Header header                 # the image's stamp and frame_id
bool ok                                # the pose passed every check (and was published on target_pose)
string status                          # ok, no_target, too_few_corners, pnp_failed, rms_too_high, too_oblique
string reason                          # why not ok, for people ("" when ok)
bool has_pose                          # pose is set (ok, or rejected by the rms_too_high / too_oblique checks)
geometry_msgs/Pose pose                # camera_T_target
float64 rms_px                         # reprojection RMS over the corners (px)
float64 obliquity_deg                  # angle between the target's normal and the line of sight to it (deg)
uint32 corners                         # corners used for the pose
uint32 tags                            # apriltag_grid: tags used
geometry_msgs/Point32[] image_points   # detected corners: x = u, y = v (px; pixel centres at integers), z = 0
geometry_msgs/Point32[] target_points  # the same corners in the target frame (metres), same order
uint32[] point_ids                     # corner ids, same order: chessboard r * cols + c; grid 4 * tag index + k
