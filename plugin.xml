<!-- rqt_handeye as an rqt plugin: in rqt, Plugins > Robot Tools > Hand-Eye Calibration; alone, the rqt option
     standalone with the name handeye_ata.rqt_handeye (see the README). The class is in the Python package
     src/handeye_ata (installed by catkin_python_setup). An XML comment may not hold two dashes in a row. -->
<library path="src">
  <class name="handeye_ata/HandEyeCalibration" type="handeye_ata.rqt_handeye.plugin.HandEyePlugin"
         base_class_type="rqt_gui_py::Plugin">
    <description>
      The calibration session of a running handeye_calibrator: live status, samples, take / remove / reset /
      save / load, compute with the result's uncertainty, verdict and cross-validation, save the calibration.
    </description>
    <qtgui>
      <group>
        <label>Robot Tools</label>
        <icon type="theme">folder</icon>
        <statustip>Plugins related to robot tools.</statustip>
      </group>
      <label>Hand-Eye Calibration (handeye_ata)</label>
      <icon type="theme">camera-photo</icon>
      <statustip>Take samples and calibrate with a running handeye_calibrator node.</statustip>
    </qtgui>
  </class>
</library>
