# auto_collect: drives a CRTK arm through the calibrator's next-best poses (launch/demo_auto.launch). Values for the
# simulated ECM of config/simulation/ecm.yaml; on a real dVRK set the joint limits to the taught workspace.
arm: /ECM                         # namespace of the arm's move_jp, measured_js and operating_state (dVRK 2.x)
calibrator: /handeye_calibrator   # the calibrator node (its take_sample, list_samples, suggest_next_pose services)
compute_service: /compute_handeye # the calibration service
joint_lower: [-0.1745, -0.1745, 0.050, -0.7854]  # rad, rad, m, rad in measured_js order: no goal below these
joint_upper: [0.1745, 0.1745, 0.075, 0.7854]     # and none above
max_step: [0.0873, 0.0873, 0.010, 0.2618]        # per move_jp (5 deg, 5 deg, 10 mm, 15 deg): longer moves are split
tolerance: [0.0087, 0.0087, 0.001, 0.0087]       # settled when measured_js is within this of the goal (0.5 deg, 1 mm)
require_operating_state: true     # move only an ENABLED, homed arm, and wait for is_busy to clear after each move_jp
move_timeout_s: 20.0              # s; a move_jp not complete by then stops the collection (the arm holds)
settle_s: 0.5                     # s; wait this long at each pose before the sample
pose_budget: 20                   # most samples (those already taken count); also ends at the calibrator's goal
take_attempts: 3                  # ~take_sample calls per pose before it is skipped (the next pose avoids it)
max_missed_poses: 3               # poses in a row without a sample: the collection stops with a message
# box_min: [-0.02, -0.02, 0.04]   # m; optional: refuse a goal whose effector position is outside this box
# box_max: [0.02, 0.02, 0.08]
