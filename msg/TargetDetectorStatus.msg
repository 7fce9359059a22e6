# Counters of everything target_detector received since it started (published on ~status at status_rate_hz and
# after every bad input). Stereo: one image = one synchronised pair; bad input is counted per image.
std_msgs/Header header          # time of publication
uint64 images_received          # images (mono) or synchronised pairs (stereo)
uint64 skipped_rate             # not processed because of max_rate_hz
uint64 dropped                  # not processed: a newer image (stereo: pair) came while the detector was busy
uint64 unpaired                 # stereo: images without a partner within sync_max_interval_s (or still awaiting it)
uint64 detections_ok            # poses published
uint64 target_not_found         # status no_target
uint64 too_few_corners          # status too_few_corners (apriltag_grid: fewer than min_tags)
uint64 rms_too_high             # status rms_too_high
uint64 too_oblique              # status too_oblique
uint64 pnp_failed               # status pnp_failed
uint64 stereo_inconsistent      # both poses found but they disagree with stereo_check.left_T_right
uint64 bad_encoding             # images cv_bridge cannot convert to mono8 (e.g. 32FC1 depth)
uint64 empty_image              # images of zero size, or with less data than step x height
uint64 missing_camera_info      # images before any camera_info arrived (and no camera file given)
uint64 camera_info_mismatch     # invalid camera_info, or an image whose size is not the calibration's
string last_problem             # the latest bad input or rejection and its reason ("" if none yet)
float64 last_latency_s          # wall time from the arrival of the last image (pair) processed to its results (s)
float64 max_latency_s           # the largest of them since the start (s)
