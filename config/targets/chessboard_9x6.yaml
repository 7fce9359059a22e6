# A 9 x 6 inner-corner chessboard with 23.6 mm squares (10 x 7 squares, 236 x 165 mm): A4 at 100 %.
# Target frame: origin at the top-left inner corner, x along the rows of corners (9), y down the columns (6),
# z into the board. cols + rows odd: one reading (even: symmetric, two readings the calibration decides).
type: chessboard        # cols x rows inner corners
cols: 9                 # inner corners along the target's x axis
rows: 6                 # inner corners along the target's y axis
square_size: 0.0236     # metres, edge of one square
