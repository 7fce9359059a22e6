# Eq. 30 cross-validation of a calibration, without ground truth: each held-out sample's camera pose predicted from
# its robot pose by a calibration of the other samples, and compared with the measured one (the result file's
# `validation`).
string scheme                      # leave-one-out | K-fold; "" = not run (disabled, or too few samples)
int32 folds
int32 failed_folds                 # folds whose calibration failed (too few motions without their samples)
float64 median_rotation_deg        # prediction error over the held-out samples
float64 median_translation_mm
float64 max_rotation_deg
float64 max_translation_mm
bool has_pixels                    # also in pixels (a camera model and the target's points)
float64 median_pixels
float64 max_pixels
handeye_ata/Residual[] predictions # per held-out sample: its index and prediction error (deg, mm)
