# A tiny 9 x 6 inner-corner chessboard (2.5 mm squares, 25 x 17.5 mm) for an endoscope 40-80 mm away, as in
# the simulated da Vinci session (config/simulation/ecm.yaml, make demo).
type: chessboard        # cols x rows inner corners
cols: 9                 # inner corners along the target's x axis
rows: 6                 # inner corners along the target's y axis
square_size: 0.0025     # metres, edge of one square
