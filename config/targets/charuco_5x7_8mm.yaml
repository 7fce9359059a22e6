# A small ChArUco board (5 x 7 squares of 8 mm, 6 mm markers of DICT_4X4_50, ids 0..16; 40 x 56 mm) for working
# distances of 0.1-0.25 m, as in the tests.
type: charuco           # chessboard squares with ArUco markers in the white ones
cols: 5                 # squares along the target's x axis
rows: 7                 # squares along the target's y axis (must be odd)
square_size: 0.008      # metres
marker_size: 0.006      # metres, edge of a marker's black square
dictionary: DICT_4X4_50 # OpenCV predefined ArUco dictionary
first_id: 0             # id of the first marker (square (1, 0)); ids increase along x, then y
