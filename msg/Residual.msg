# How far one calibration sample is from the calibrated model (see the result file's `residuals`).
int32 index              # index of the sample in the session's sample list
float64 rotation_deg     # rotation residual, degrees
float64 translation_mm   # translation residual, millimetres
