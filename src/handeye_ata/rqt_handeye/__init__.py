"""rqt_handeye: the calibration session of a running handeye_calibrator in a GUI (python_qt_binding).

An rqt plugin (plugin.xml at the package's root; `rqt --standalone handeye_ata.rqt_handeye` where rqt is
installed) and a program of its own on the same widget (`rosrun handeye_ata rqt_handeye`, `calibrate.launch
gui:=true`). Modules: `session` (the node's services and the views derived from them, no Qt), `widget` (the
widget), `plots` (the rotation-axes and residual plots), `plugin` (the rqt plugin class), `standalone` (the
program).
"""
