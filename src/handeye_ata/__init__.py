"""handeye_ata's Python side: pose maths, where the package's files are, and the session simulator.

The ROS message and service modules generated from msg/ and srv/ (handeye_ata.msg, handeye_ata.srv) live in
this same package once the workspace is built.
"""
