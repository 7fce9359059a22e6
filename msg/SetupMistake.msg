# A setup mistake the samples show (include/handeye_ata/pipeline/diagnosis.h; the result file's `diagnosis`): the
# samples agree once re-read under it, and the calibration as given is not to be used.
string cause                # target_scale | translation_units | robot_pose_inverted | setup_swapped |
                            # camera_pose_inverted | pairing_shift | stereo_swapped
string[] same_as            # causes the same re-reading explains (the samples cannot tell them from `cause`)
string summary              # one line
string[] fix                # what to change, in the order of cause and same_as
bool has_factor
float64 factor              # target_scale, translation_units: what the camera translations must be multiplied by
float64 factor_sigma        # its 1-sigma
bool has_shift
int32 shift                 # pairing_shift: camera pose i belongs with robot pose i + shift
bool has_time_offset
float64 time_offset_s       # pairing_shift of a moving stream: camera stamp minus robot stamp of the same instant
int32[] samples             # the samples the re-reading used, when not all of them
string[] figures            # the judge's figures (names as in the result file)...
float64[] given             # ...as given...
float64[] reread            # ...and as re-read (NaN where one of them has none)
float64 difference_sigmas   # held-out prediction, re-read minus as given, sample by sample in standard errors
