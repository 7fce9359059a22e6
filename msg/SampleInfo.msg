# One sample of the session (~list_samples). Poses: translation in metres, rotation [x, y, z, w].
int32 index                        # position in the session's sample list (what ~remove_sample takes)
float64 stamp                      # camera stamp, seconds
geometry_msgs/Transform robot      # pose of robot_effector_frame in robot_base_frame, interpolated at the stamp
geometry_msgs/Transform camera     # pose of target_frame in camera_frame
bool has_right                     # stereo: camera_right is set
geometry_msgs/Transform camera_right  # pose of target_frame in camera_right_frame
bool symmetric                     # the target looks the same turned (a symmetric chessboard): the sample has
                                   # a second reading, which /compute_handeye picks between (its `turned`)
