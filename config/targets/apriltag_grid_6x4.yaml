# A 6 x 4 grid of tag36h11 tags, 30 mm black squares, 7.5 mm apart (ids 0..23; 217 x 142 mm with borders).
# Any subset of its tags gives a pose (detection.min_tags in config/target_detector.yaml sets how many).
# Target frame: origin at the top-left corner of tag first_id's black square, x along the columns, y down the
# rows, z into the board.
type: apriltag_grid     # a single tag is a 1 x 1 grid
family: tag36h11        # libapriltag family: tag36h11, tag36h10, tag25h9, tag16h5, tagStandard41h12, tagStandard52h13
cols: 6                 # tags along the target's x axis
rows: 4                 # tags along the target's y axis
tag_size: 0.030         # metres, edge of the tag's black square
tag_spacing: 0.0075     # metres between neighbouring tags' black squares (at least 2 cells = tag_size / 4 for tag36h11)
first_id: 0             # id of the tag at column 0, row 0; ids increase along x, then y
