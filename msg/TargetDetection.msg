# One detection of the calibration target in one camera image (target_detector node).
# pose = camera_T_target: the pose of the target frame (docs/detection.md, "Target frame") in the camera optical frame
# header.frame_id, metres; orientation quaternion (x, y, z, w).
std_msgs/Header header                 # the image's stamp and frame_id
bool ok                                # the pose passed every check (and was published on target_pose)
string status                          # ok, no_target, too_few_corners, pnp_failed, rms_too_high, too_oblique
string reason                          # why not ok, for people ("" when ok)
bool has_pose                          # pose is set (ok, or rejected by the rms_too_high / too_oblique checks)
geometry_msgs/Pose pose                # camera_T_target
bool has_covariance                    # covariance is set (with the pose, unless the corners leave it undetermined)
float64[36] covariance                 # 6x6 row-major covariance of the pose as a samples file's camera_covariance:
                                       # of [log(R^T R_measured); R^T (t_measured - t)], rad and m, on the TARGET
                                       # frame's axes, rotation first (docs/file_formats.md); ~target_pose_with_covariance
                                       # carries the same in ROS's PoseWithCovariance convention
float64 sigma_px                       # the corners' pixel noise the covariance is scaled by (px)
float64 rms_px                         # reprojection RMS over the corners (px)
float64 obliquity_deg                  # angle between the target's normal and the line of sight to it (deg)
uint32 corners                         # corners used for the pose
uint32 tags                            # apriltag_grid: tags used; charuco: markers seen
geometry_msgs/Point[] image_points     # detected corners: x = u, y = v (px; pixel centres at integers), z = 0
geometry_msgs/Point[] target_points    # the same corners in the target frame (metres), same order
uint32[] point_ids                     # corner ids, same order: chessboard r * cols + c; grid 4 * tag index + k;
                                       # charuco r * (cols - 1) + c
bool symmetric                         # the target looks the same turned (a chessboard with cols + rows even): the
                                       # image has a second reading, pose * target_T_turned
geometry_msgs/Pose target_T_turned     # with symmetric: the turn to the other reading, in the target frame
# The camera model the image points are in (the one the pose was computed with)
uint32 image_width                     # px
uint32 image_height                    # px
float64[9] K                           # pinhole matrix, row-major (px)
float64[] D                            # distortion, OpenCV order k1, k2, p1, p2[, k3[, k4, k5, k6]]; empty = none
float64[9] camera_R_image              # rotation of the image frame in the camera frame, row-major: identity for raw
                                       # images, the rectification's R^T for rectified ones
