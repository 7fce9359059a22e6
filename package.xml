<?xml version="1.0"?>
<package format="3">
  <name>handeye_ata</name>
  <version>0.1.0</version>
  <description>
    Hand-eye calibration for surgical and general robots: the Adjoint Transformation Algorithm (ATA) and
    stereo hand-eye formulation of Pachtrachai et al. (Ann. Biomed. Eng. 2018), classic solvers (Tsai-Lenz,
    Park-Martin, Daniilidis, IDQ), errors-in-variables refinement with Ceres, and ROS tools around them.
  </description>
  <maintainer email="handeye-ata@example.org">handeye_ata developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <!-- catkin_python_setup() installs the Python package src/handeye_ata with setup.py -->
  <buildtool_depend>python3-setuptools</buildtool_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_srvs</depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <!-- ROS node -->
  <depend>sensor_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_msgs</depend>
  <depend>rosbag</depend>
  <depend>topic_tools</depend>
  <depend>visualization_msgs</depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <depend>eigen</depend>
  <depend>libceres-dev</depend>
  <depend>yaml-cpp</depend>
  <depend>boost</depend>
  <!-- detection; OpenCV also serves the benchmark (calibrateHandEye for comparisons) -->
  <depend>cv_bridge</depend>
  <depend>image_transport</depend>
  <depend>message_filters</depend>
  <depend>libopencv-dev</depend>
  <!-- ChArUco targets: OpenCV's aruco module -->
  <depend>libopencv-contrib-dev</depend>
  <depend>apriltag</depend>
  <depend>libcairo2-dev</depend>
  <depend>libpng-dev</depend>
  <!-- camera files (YAML and INI) and pinhole models of ROS cameras -->
  <depend>camera_calibration_parsers</depend>
  <depend>image_geometry</depend>
  <!-- end to end: the simulator (numpy, OpenCV's Python projection), the visual check, its smoke test -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>rviz</exec_depend>
  <!-- The Python tools (handeye_demo, view_screenshot, simulate_bag) start roslaunch, rosbag play, rosparam dump and
       rosnode, wait for the master with rosgraph, find the package's files and executables with rospkg and roslib;
       view_screenshot runs rviz under Xvfb and saves the screen with ImageMagick's import (its rostest too). -->
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosnode</exec_depend>
  <exec_depend>rosparam</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>roslib</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>xvfb</exec_depend>
  <exec_depend>imagemagick</exec_depend>
  <!-- plot_benchmarks.py: the benchmark's figures -->
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- rqt_handeye (src/handeye_ata/rqt_handeye): Qt through python_qt_binding; an rqt plugin (plugin.xml) where rqt_gui
       and rqt_gui_py are installed (Debian packages neither: there rqt_handeye runs as a program of its own) -->
  <exec_depend>python_qt_binding</exec_depend>
  <exec_depend>rqt_gui</exec_depend>
  <exec_depend>rqt_gui_py</exec_depend>

  <test_depend>gtest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>rostest</test_depend>

  <export>
    <rqt_gui plugin="${prefix}/plugin.xml"/>
  </export>
</package>
