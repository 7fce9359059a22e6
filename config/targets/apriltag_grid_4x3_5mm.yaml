# A tiny 4 x 3 grid of tag36h11 tags (5 mm, 1.25 mm apart, ids 0..11; 24 x 18 mm black squares) for an
# endoscope 40-80 mm away (config/simulation/ecm.yaml with target.file set to this file).
type: apriltag_grid     # a single tag is a 1 x 1 grid
family: tag36h11        # libapriltag family
cols: 4                 # tags along the target's x axis
rows: 3                 # tags along the target's y axis
tag_size: 0.005         # metres, edge of the tag's black square
tag_spacing: 0.00125    # metres between neighbouring tags' black squares (tag36h11: at least tag_size / 4)
first_id: 0             # id of the tag at column 0, row 0; ids increase along x, then y
