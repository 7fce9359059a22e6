# Solver settings of handeye_ata, read by `handeye_calibrate --config FILE` and by the calibration node.
# Every key is optional; the value shown is the default. Units are in the key names. Every key is also a flag of
# handeye_calibrate (ata.tolerance is --ata-tolerance; --help lists them with their ranges); a value outside its
# range, not finite, or a key given twice is an error naming the key.

method: ata                 # ata | idq | tsai | park | daniilidis
refine: auto                # auto (reprojection when every sample has corners and the file has camera_info and
                            # target_points, else pose) | none | motion (Eq. 18 over motions) | pose (errors-in-
                            # variables ML over poses) | reprojection (the same over every corner, in pixels)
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
pixel_loss: huber           # `reprojection`: loss on each corner: none | huber | cauchy
pixel_loss_scale: 3.0       # ...quadratic up to this many pixel sigmas per image axis (unitless)
never_worse: true           # keep the closed-form result when the refined one predicts held-out samples (Eq. 30)
                            # worse (needs validation.enabled; both are reported)
never_worse_margin: 0.05    # ...by more than this fraction (unitless)...
never_worse_sigmas: 2.0     # ...and by more than this many standard errors, sample by sample (unitless)
reprojection_check: true    # refine auto with corners: also run the pose refinement, and use it when the
                            # reprojection one predicts held-out samples worse by never_worse_margin and
                            # never_worse_sigmas (lens distortion the camera model lacks, a board that is not
                            # flat: errors the corners' noise does not explain; needs validation.enabled)
refine_camera_model: auto   # the reprojection refinement also estimates each camera's fx, fy, cx, cy, k1, k2
                            # (tangential terms and k3 stay as in the file): auto (also run it, and use it only
                            # when it predicts held-out images better by never_worse_margin and never_worse_sigmas;
                            # needs validation.enabled) | on | off. The refined model is in the result (`camera_model`)
                            # and handeye_calibrate writes it as a camera_info file beside --output
camera_model_warning_sigmas: 5.0  # auto with the file's model kept: warn when the model refined on every sample is
                            # further than this many of its own sigmas from the file's in fx, fy, cx, cy, k1 or k2...
camera_model_warning_px: 1.0  # ...and moves an image corner by more than this, px
camera_model_prior:         # the priors of those numbers, Gaussian at the camera file's values (0 keeps one fixed)
  focal_fraction: 0.05      # 1-sigma of fx, fy, a fraction of the file's (unitless; 0.05 = 5 %)
  principal_point_px: 10.0  # 1-sigma of cx, cy, px
  radial: 0.1               # 1-sigma of k1, k2 (unitless, on normalised image coordinates)
camera_noise_check: true    # camera poses whose noise was estimated in PnP's terms (see noise_estimation): also
                            # run the refinement with one camera sigma per kind, and use it when PnP's terms
                            # predict held-out samples worse in rotation and translation (never judged in
                            # pixels: they hardly see the optical axis; needs validation.enabled)...
camera_noise_check_sigmas: 1.0  # ...by more than this many standard errors, sample by sample (unitless)
never_worse_min_samples: 6  # these checks are skipped with fewer samples (their folds could not tell two
                            # results apart)
stereo_check_threshold: 5.0 # a given stereo extrinsic further than this many expected sigmas (unitless) from
                            # the one the samples imply is reported as wrong

revisits:                   # samples taken again at one pose (within the robot's repeatability) repeat much of its error
  correlation: 0.8          # 0..1; the share of a sample's error variance a revisit repeats (the arm's kinematic error
                            # there, the camera's view-dependent bias); the pose refinement's covariance is widened to
                            # what its equal weighting gives under it (0 = visits independent, the covariance as is);
                            # with 3 revisits or more the correlation they show is used instead (the result's notes
                            # say which), by the calibration and by the node's next-pose advisor alike
  repeat_rotation_deg: 0.5  # deg; samples closer than this rotation and this translation are one pose
  repeat_translation_mm: 0.5  # mm

accuracy_goal:              # what the verdict calls good: the predicted 1-sigma (largest axis) of the hand-eye transform
  rotation_deg: 0.5         # deg; good at or below it, fair up to three times it, poor beyond (the motions say why)
  translation_mm: 2.0       # mm; the same for the translation

diagnosis:                  # setup mistakes: the samples re-read under each (wrong target size, millimetres as metres,
                            # robot or camera poses inverted, setup swapped, pairing off, stereo cameras swapped)
  enabled: true             # true | false; a mistake found is reported (handeye_calibrate exits 3, the node refuses)
  trigger_noise_units: 3.0  # search the re-readings when the samples disagree beyond this many prior sigmas (unitless)
  screen_ratio: 2.0         # refine a re-reading whose closed-form residual is this many times smaller (unitless)
  margin: 2.0               # report it when it predicts held-out samples (Eq. 30) this many times better (unitless)...
  sigmas: 3.0               # ...and by more than this many standard errors, sample by sample (unitless)
  scale_margin: 1.25        # target_scale (one factor more than the samples as given, tested by scale_sigmas first):
  scale_held_out_sigmas: 2.0  # held-out this many times better, by this many standard errors (unitless)
  plausible_rotation_deg: 3.0     # deg; and only when its held-out errors (medians) are within this noise of a rig...
  plausible_translation_mm: 25.0  # mm; ...and this
  min_scale_error: 0.02     # target_scale: a factor further from 1 than this fraction (unitless)...
  scale_sigmas: 5.0         # ...and than this many of its own 1-sigma (unitless)
  baseline_sigmas: 4.0      # target_scale on a stereo rig with a given extrinsic: the baseline its stereo pairs measure
                            # off the given one by min_scale_error and this many of its 1-sigma (unitless)
  units_tolerance: 0.03     # translation_units: a factor within this fraction (or 2 sigma) of a power of ten, or more
                            # than sqrt(10) times away from 1 (unitless)
  max_shift: 2              # pairing_shift: camera poses paired 1 .. this many samples off, both ways
  screen_max_pairs: 2000    # motions of each closed-form re-reading (a subsample above it)
  min_time_offset_s: 0.01   # s; pairing_shift of a moving stream (stamps at most 0.1 s apart): offsets beyond this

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

# Noise (Eq. 26 model), the weights of the `pose` and `reprojection` refinements. `sigmas: auto` (the default)
# estimates every level from the refinement's own residuals (variance components) and reports each with how well
# the data determine it; the built-in values below are then only its start and a weak prior. A mapping of sigmas
# (any of the keys below, the others keep their defaults) starts and anchors the estimate instead (a prior of
# noise_estimation.prior_dof), or, with fix_sigmas: true, is used as it is.
sigmas: auto
#  robot_rotation_deg: 0.2       # robot end-effector orientation accuracy, deg (1 sigma per axis)
#  robot_translation_m: 0.0005   # robot end-effector position accuracy, m
#  camera_rotation_deg: 0.1      # target pose in the camera, orientation, deg (about every axis; about the
#                                # target's in-plane axes when camera_rotation_normal_deg is given)
#  camera_translation_m: 0.0005  # target pose in the camera, position, m (along every axis; across the optical
#                                # axis when camera_translation_axial_m is given)
#  camera_rotation_normal_deg: 0.1      # ...orientation about the target's normal, deg (default: camera_rotation_deg)
#  camera_translation_axial_m: 0.0005   # ...position along the optical axis, m (default: camera_translation_m)
#  stereo_rotation_deg: 0.05     # stereo extrinsic (right camera in the left frame), orientation, deg
#  stereo_translation_m: 0.0002  # stereo extrinsic, position, m
#  camera_covariance_scale: 1.0  # factor on the samples' own camera_covariance (unitless)
#  pixel_px: 0.5                 # corner noise per image axis (`reprojection`), px
fix_sigmas: false           # true: use the sigmas mapping as it is (the covariance is then scaled by the reduced chi-square)

noise_estimation:           # the variance-component estimate of the sigmas (sigmas auto or a mapping without fix_sigmas)
  prior_dof: 1.0            # weight of the prior sigmas against a group's redundancy, in residual degrees of freedom
  max_iterations: 30        # estimate-and-resolve iterations
  tolerance: 0.01           # stop when no variance changes by more than this fraction (unitless)
  max_relative_uncertainty: 0.5   # a sigma known worse than this (relative 1-sigma) is reported as not determined
  separability_correlation: 0.9   # two groups whose estimates correlate below -this are reported as not separable
  split_shares: [0.1, 0.5, 0.9]   # where robot and camera noise of one kind are not separable: robot shares of
                                  # their combined variance compared by the Eq. 30 cross-validation...
  split_effect_sigmas: 0.1        # ...unless the extreme shares move the result by less than this many of its sigmas
  camera_model: pnp               # camera poses without their own covariance: pnp estimates their noise in PnP's
                                  # terms (about the target's normal apart from its tilt, along the optical axis
                                  # apart from across it) and merges a pair into one sigma where the data cannot
                                  # tell its two apart | isotropic: one sigma for rotation, one for translation
  anisotropy_sigmas: 1.0          # pnp: a pair is kept apart only when its two variances (on their priors) differ
                                  # in PnP's direction (more along the optical axis than across it, less about the
                                  # normal than the tilt) by this many standard errors of that difference or more;
                                  # else, and always the other way round, merged (unitless)
