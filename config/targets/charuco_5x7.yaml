# A ChArUco board for A4 paper: 5 x 7 squares of 35 mm (175 x 245 mm), 26 mm markers of OpenCV's DICT_5X5_100,
# ids 0..16; 24 inner corners. The same board as OpenCV's CharucoBoard_create(5, 7, 0.035, 0.026, DICT_5X5_100).
type: charuco           # chessboard squares with ArUco markers in the white ones
cols: 5                 # squares along the target's x axis
rows: 7                 # squares along the target's y axis (must be odd)
square_size: 0.035      # metres
marker_size: 0.026      # metres, edge of a marker's black square
dictionary: DICT_5X5_100   # OpenCV predefined ArUco dictionary
first_id: 0             # id of the first marker (square (1, 0)); ids increase along x, then y
