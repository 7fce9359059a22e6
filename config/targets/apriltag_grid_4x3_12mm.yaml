# A small 4 x 3 grid of tag36h11 tags (12 mm, 3 mm apart, ids 10..21; 60 x 45 mm with borders) for working
# distances of 0.1-0.3 m, as in the tests and the benchmark.
type: apriltag_grid     # a single tag is a 1 x 1 grid
family: tag36h11        # libapriltag family
cols: 4                 # tags along the target's x axis
rows: 3                 # tags along the target's y axis
tag_size: 0.012         # metres, edge of the tag's black square
tag_spacing: 0.003      # metres between neighbouring tags' black squares
first_id: 10            # id of the tag at column 0, row 0; ids increase along x, then y
