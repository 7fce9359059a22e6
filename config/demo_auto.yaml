# Overlay of config/handeye_calibrator.yaml for guided collection on the simulated ECM (launch/demo_auto.launch,
# `make demo-auto`): samples are taken on request (auto_collect calls ~take_sample at each pose) and the next-best
# pose is searched in the simulated arm's joint ranges (config/simulation/ecm.yaml).
setup: eye_in_hand
robot_source: topic
mode: manual                      # auto_collect asks for each sample
take_timeout_s: 8.0               # s; images come at 5 Hz once the arm has settled and the view is rendered
max_age_s: 3.0                    # s; the arm is still at every sample, so a detector slowed by a busy machine may lag
still_window_s: 0.3               # s
stereo_tolerance_s: 0.01          # s
next_pose:
  workspace: rcm
  candidates: 1000
  criterion: a_optimal
  goal_rotation_deg: 0.06         # deg; reached by this simulated arm in about 15-20 poses (0.05 deg and 0.1 mm
  goal_translation_mm: 0.2        # mm; take about 50: the translation along the shaft is the slowest to shrink)
  prior_hand_eye: {translation: [0.0, 0.0, 0.0], rotation: [0.0, 0.0, 0.7071068, 0.7071068]}  # the camera turned
                                  # 90 deg about the shaft, as mounted (the nominal mount, not the truth)
  prior_rotation_deg: 2.0         # deg; how far the nominal mount may be off (the simulated one is 1.4 deg, 5 mm off)
  prior_translation_mm: 5.0       # mm
  margin_px: 12.0                 # px; as the simulator's camera.margin_px
  max_obliquity_deg: 55.0         # deg; as camera.max_obliquity_deg
  rcm:
    convention: simple            # the simulator's chain
    lower: [-10.0, -10.0, 50.0, -45.0]   # [yaw deg, pitch deg, insertion mm, roll deg]: robot.*_deg, insertion_mm
    upper: [10.0, 10.0, 75.0, 45.0]
    joint_names: [outer_yaw, outer_pitch, insertion, outer_roll]
