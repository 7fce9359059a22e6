<?xml version="1.0"?>
<!-- A package that uses handeye_ata's public headers and libraries, built by .ci/install_check against an
     install space: what a downstream user's package needs from handeye_ata's exports. -->
<package format="3">
  <name>handeye_ata_downstream_check</name>
  <version>0.0.0</version>
  <description>Builds against handeye_ata's installed headers and libraries (CI only).</description>
  <maintainer email="handeye-ata@example.org">handeye_ata developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>handeye_ata</depend>
</package>
