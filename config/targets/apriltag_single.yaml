# A single tag36h11 tag, id 0, with a 48 mm black square.
type: apriltag_grid     # a single tag is a 1 x 1 grid
family: tag36h11        # libapriltag family
cols: 1                 # tags along the target's x axis
rows: 1                 # tags along the target's y axis
tag_size: 0.048         # metres, edge of the tag's black square
tag_spacing: 0.012      # metres between neighbouring tags (unused for a single tag)
first_id: 0             # the tag's id
