# A simulate_bag --config overlay (not a profile): a session that keeps moving, the camera streaming at 30 Hz all the
# way and stamping its images 50 ms late (a driver stamping on arrival). What the camera-robot time offset estimate
# needs (docs/benchmarks.md, "Time offset"); with the ecm profile: simulate_bag --config config/simulation/moving_session.yaml
session:
  poses: 12                    # poses visited
  pause_s: 0.1                 # s; barely stopping at each
  move_s: 1.5                  # s; moves of the ecm profile's ranges (roll +-45 deg) take this long
camera:
  right_file: ""               # mono: the offset is the camera's, and half the images to render
  images_per_pause: 1          # images in each short pause...
  images_per_move: 45          # ...and during each move: 30 Hz over 1.5 s
  supersample: 1               # rays per pixel along each axis (a faster render)
  stamp_offset_s: 0.05         # s; image stamp minus capture instant: the offset to estimate
