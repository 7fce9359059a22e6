# The Python package handeye_ata (src/handeye_ata): catkin_python_setup() in CMakeLists.txt installs it into the
# workspace's devel and install spaces, beside the generated handeye_ata.msg and handeye_ata.srv. Not for pip.
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=['handeye_ata', 'handeye_ata.simulation', 'handeye_ata.rqt_handeye'],
                                 package_dir={'': 'src'}))
