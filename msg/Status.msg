# Progress of a calibration session, published on ~status at status_rate_hz and whenever a sample is taken.
Header header
string mode                        # manual | auto
int32 samples                      # samples of this session in samples_file (on disk)
int32 samples_in_memory            # samples of this session; more than `samples` while writing fails (write_error)
string write_error                 # why the samples file is behind memory (a full disk...); "" when it is up to date
string samples_file
int32 pending                      # camera observations waiting for the robot poses (and the right camera) to pass
                                   # their stamp
int32 pause_observations           # valid observations of the current pause so far (0 = no pause being averaged)
bool robot_still                   # the robot moved less than the stillness thresholds over the last window
                                   # (false as long as no robot pose has come: see robot_poses)
bool sample_requested              # a ~take_sample request is waiting for a valid pair
int32 robot_poses                  # robot poses received and buffered
int32 observations                 # left (or only) camera observations received
int32 valid_pairs                  # observations that passed every check
int32 skipped_close                # auto mode: pauses whose sample was too close to a sample already taken
# Camera observations rejected, by reason (config/handeye_calibrator.yaml explains the thresholds)
int32 rejected_not_finite          # NaN or infinite value
int32 rejected_non_unit_quaternion # quaternion norm off by more than quaternion_tolerance
int32 rejected_stale               # arrived after the pairing had decided past its stamp (out of order, or
                                   # more than max_age_s behind the robot poses)
int32 rejected_extrapolation       # no robot poses on both sides of the stamp (its stillness window)
int32 rejected_gap_too_large       # robot poses around the stamp more than max_gap_s apart
int32 rejected_moving              # the robot moved within the stillness window
int32 rejected_no_right_match      # stereo: no right observation within stereo_tolerance_s
int32 rejected_wrong_frame         # target pose in another frame than the camera's (not transformed, or no TF)
int32 rejected_stereo_inconsistent # stereo: left and right poses disagree with the extrinsic beyond stereo_check_*
int32 rejected_inconsistent        # disagrees with the other observations of its pause (or no majority in it)
int32 rejected_short_pause         # its pause had fewer than pause_min_observations agreeing observations
int32 pauses_refused               # pauses that gave no sample: fewer than pause_min_observations agreeing
                                   # observations (or no majority agreeing)
int32 rejected_future              # observations stamped more than max_future_s ahead of the clock
int32 robot_poses_rejected         # robot poses with NaN/inf, a non-unit quaternion, or from the future
int32 robot_poses_future           # robot poses (or TF transforms) stamped more than max_future_s ahead of the clock
string last_rejection              # reason and detail of the last rejected observation
float64 last_skew_s                # last valid pair: camera stamp to the nearest robot pose interpolated from; -1 = none
float64 last_gap_s                 # last valid pair: spacing of the two robot poses interpolated between; -1 = none
int32 last_pause_observations      # the last sample taken: observations of its pause averaged into it (0 = none
                                   # yet; a pause skipped as too close or refused does not count)
float64 last_jitter_rotation_deg   # ...their scatter about the sample's camera pose: RMS rotation (deg; -1 = unknown)
float64 last_jitter_translation_mm # ...and RMS translation (mm; -1 = unknown): the camera's jitter
# Motion diversity of the samples taken (what the calibration will see)
float64 axis_spread_deg            # spread of the robot motions' rotation axes: 0 = all parallel (degenerate)
float64 max_rotation_deg           # largest rotation between two samples
float64 max_translation_mm         # largest translation between two samples
string[] warnings                  # plain-language advice on the motions, and input problems that last until
                                   # solved (TF lookups, a robot pose in another frame than robot_base_frame, ...)
string[] waiting_for               # what has not come yet: each topic (its type) or TF frames, and what it is for
string stereo_extrinsic_source     # where the stereo extrinsic came from: tf | camera_info | parameter | samples_file; "" = unknown or mono
float64 time_offset_s              # the camera-robot time offset the pairing applies now (s): a camera stamp t is
                                   # paired with the robot pose at t - time_offset_s
string time_offset_source          # where it came from: "parameter time_offset_s", the time_offset_s auto note
                                   # (the estimate in time_offset_file, or none yet), "estimated by /compute_handeye
                                   # ..." after an estimate; "" when the offset is 0 and nothing sets it
# The next-best pose (config/handeye_calibrator.yaml, next_pose); empty / 0 when there is none
string next_pose_hint              # the move to it from the current pose, for a person ("roll +30.0 deg, pitch -8.0 deg"),
                                   # or why there is no suggestion
float64[3] predicted_sigma_rotation_deg     # predicted 1-sigma per axis after a sample there (deg)
float64[3] predicted_sigma_translation_mm   # (mm)
float64 next_pose_gain             # relative drop of the equivalent 1-sigma it brings (0..1)
int32 distinct_poses               # the samples' distinct poses: those within the solver's
                                   # revisits.repeat_rotation_deg and repeat_translation_mm of an earlier one are
                                   # revisits (config/calibration.yaml; counted whether or not next_pose is on)
# The session's settings, so that a client (rqt_handeye) needs nothing else to call the node
string setup                       # eye_in_hand | eye_on_base
string compute_service             # the compute service's resolved name (parameter compute_service)
string method                      # the defaults of a compute request with empty fields: method,
string refine                      # refinement (auto | none | motion | pose | reprojection)
string stereo                      # and stereo mode (auto | on | off)
string[] methods                   # the methods a compute request can name
# The last /compute_handeye's setup mistakes (msg/SetupMistake.msg), one line each ("cause: summary"); empty = none
string[] diagnosis
