# The CRTK arm state, field for field crtk_msgs/OperatingState (crtk_msgs 1.1.0 and later; crtk_msgs/operating_state in
# 1.0.0 has the same fields), so that its md5sum is the same: auto_collect subscribes to the arm's operating_state
# without crtk_msgs installed, accepting any message type with this md5sum, and the simulated arm publishes it under
# the name crtk_msgs/OperatingState as a dVRK 2.2 does.
#
# Standard states include DISABLED, ENABLED, PAUSED and FAULT
#
Header  header
string  state
bool    is_homed
bool    is_busy
