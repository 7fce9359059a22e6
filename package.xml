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

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_srvs</depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>eigen</depend>
  <depend>libceres-dev</depend>
  <depend>yaml-cpp</depend>
  <depend>boost</depend>
  <!-- benchmark (issue 3): OpenCV's calibrateHandEye for comparisons, never linked into the core -->
  <build_depend>libopencv-dev</build_depend>

  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>

  <export>
  </export>
</package>
