# Solver settings of handeye_ata, read by `handeye_calibrate --config FILE` and by the calibration node.
# Every key is optional; the value shown is the default. Units are in the key names. Every key is also a flag of
# handeye_calibrate (ata.tolerance is --ata-tolerance; --help lists them with their ranges); a value outside its
# range, not finite, or a key given twice is an error naming the key.

method: ata                 # ata | idq | tsai | park | daniilidis
refine: pose                # none | motion (Eq. 18 over motions) | pose (errors-in-variables ML over poses)
stereo: auto                # auto (use the right camera when every sample has it) | on | off
ata_init: identity          # ATA's starting point: identity, or the name of another method
pairing: all                # motions from: all (every pair of samples) | consecutive (sample i with i+1)
max_pairs: 100000           # all pairs grow with the square of the samples: above this many, each sample is paired
                            # with max_pairs / samples others at offsets spread evenly over the recording (the result
                            # says so under `subsampled`)
min_rotation_deg: 1.0       # leave out motions rotating less than this (no rotation-axis information)
max_rotation_deg: 170.0     # leave out motions rotating more than this (near 180 deg the log is not unique)
min_axis_spread_deg: 2.0    # fail when the motions' rotation axes spread less than this (parallel axes)
refine_max_iterations: 100  # Ceres iteration cap of either refinement
robust_loss: none           # loss on each refinement residual block: none (least squares) | huber | cauchy
robust_scale: 3.0           # where the loss stops being quadratic, per residual component: in sigmas for
                            # `pose`, in median residuals at the start for `motion` (unitless)
stereo_check_threshold: 5.0 # a given stereo extrinsic further than this many expected sigmas (unitless) from
                            # the one the samples imply is reported as wrong

outliers:                   # consensus step: leave out samples whose motions disagree with the rest
  reject: true              # run it (true | false)
  threshold: 5.0            # outlier beyond this many times the median distance of the implied target pose (unitless)
  hypotheses: 100           # most 3-sample hypotheses tried (least median of squares; stops early when sure)
  min_samples: 6            # with fewer samples the step is skipped

validation:                 # Eq. 30: predict held-out camera poses from the robot poses (reported in every result)
  enabled: true             # true | false
  max_leave_one_out: 20     # leave-one-out up to this many samples...
  folds: 10                 # ...k-fold with this many folds above it

ata:                        # Adjoint Transformation Algorithm (Algorithm 1 of the paper)
  tolerance: 1.0e-4         # convergence: rotation change (rad) and relative translation change below this...
  stable_iterations: 20     # ...for this many consecutive iterations (the paper's 1e-4 and 20)
  max_iterations: 1000      # iteration cap; reaching it is reported as a warning
  weighting: residual       # Eq. 16 vs Eq. 8 row weighting: residual (by each block's residual level) | length_scale
  twist_weight: 1.0         # extra factor on that weight

sigmas:                     # pose noise (Eq. 26 model), weights of the `pose` refinement; say what your hardware does
  robot_rotation_deg: 0.2       # robot end-effector orientation accuracy, deg (1 sigma per axis)
  robot_translation_m: 0.0005   # robot end-effector position accuracy, m
  camera_rotation_deg: 0.1      # target pose in the camera, orientation, deg
  camera_translation_m: 0.0005  # target pose in the camera, position, m
  stereo_rotation_deg: 0.05     # stereo extrinsic (right camera in the left frame), orientation, deg
  stereo_translation_m: 0.0002  # stereo extrinsic, position, m
