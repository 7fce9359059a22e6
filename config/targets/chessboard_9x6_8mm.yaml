# A small 9 x 6 inner-corner chessboard (8 mm squares, 80 x 56 mm) for working distances of 0.1-0.3 m,
# as in the tests and the benchmark.
type: chessboard        # cols x rows inner corners
cols: 9                 # inner corners along the target's x axis
rows: 6                 # inner corners along the target's y axis
square_size: 0.008      # metres, edge of one square
