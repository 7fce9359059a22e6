#!/bin/bash
# Installs every Debian 12 package handeye_ata needs to build, test and run the demo.
# Idempotent: packages already installed are skipped quickly; safe to run on every `make`.
set -eu

PACKAGES=(
  # build tools
  build-essential ccache cmake catkin python3-catkin-pkg python3-setuptools ros-message-generation ros-message-runtime
  ros-cmake-modules googletest libgtest-dev
  # core libraries
  libeigen3-dev libceres-dev libopencv-dev libapriltag-dev libyaml-cpp-dev
  # ChArUco targets: OpenCV's aruco module (opencv2/aruco/charuco.hpp) is in the contrib modules
  libopencv-contrib-dev
  # target detection: cairo draws printable boards (make_target PNG/SVG/PDF), libpng writes the DPI
  libcairo2-dev libpng-dev fonts-dejavu-core
  # ROS 1 (Debian's own packages, ros_comm 1.15)
  libroscpp-dev librosconsole-dev libroslib-dev librosbag-dev librostest-dev
  libtf2-dev libtf2-ros-dev libtf2-eigen-dev libtf2-geometry-msgs-dev libtf2-msgs-dev
  libstd-msgs-dev libgeometry-msgs-dev libsensor-msgs-dev libstd-srvs-dev
  ros-std-msgs ros-geometry-msgs ros-sensor-msgs ros-std-srvs ros-tf2-msgs ros-visualization-msgs
  libcv-bridge-dev libimage-transport-dev libmessage-filters-dev
  python3-rospy python3-rosbag python3-rostest python3-roslaunch python3-rosservice
  python3-rostopic python3-rosnode python3-rosparam python3-rosgraph python3-roslib python3-rospkg
  python3-tf2-ros python3-tf2-geometry-msgs python3-cv-bridge
  python3-std-msgs python3-geometry-msgs python3-sensor-msgs
  rosbash tf2-tools rviz
  # ROS node: ShapeShifter accepts PoseStamped and TransformStamped on one topic
  libtopic-tools-dev
  # camera files (YAML and the .ini of gscam launch files) by camera_calibration_parsers, pinhole models by
  # image_geometry
  libcamera-calibration-parsers-dev libimage-geometry-dev
  # the rospy client (handeye_client) and the rostests call std_srvs/Trigger services
  python3-std-srvs
  # the next-pose suggestion's rviz marker (a ghost camera frustum)
  libvisualization-msgs-dev python3-visualization-msgs
  # python tools (simulator, benchmark plots)
  libboost-program-options-dev
  python3-numpy python3-yaml python3-opencv python3-matplotlib
  # the Python package's unit tests (make test) and the lint of the Python and C++ (make lint)
  python3-pytest flake8 clang-format
  # make lint's complexity check installs lizard from PyPI into a virtual environment of the workspace
  python3-venv
  # headless rviz smoke test
  xvfb
  # end to end: the rviz smoke test's screenshot (ImageMagick's `import -window root`)
  imagemagick
  # rqt_handeye, the calibration session's GUI (an rqt plugin where rqt is installed, standalone here): Qt 5 through
  # python_qt_binding
  python3-python-qt-binding
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install_deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${missing[@]}"
