"""Where the package's files and executables are, in a devel space, an install space or a source checkout, and a
free TCP port for a ROS master of one's own."""
import functools
import os
import socket

PACKAGE = 'handeye_ata'


class NotFound(RuntimeError):
    """A package file or executable that is not where the ROS environment says it should be."""


def _checkout_dir():
    """The source checkout this module lies in (src/handeye_ata/runtime.py), or None when it is installed."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
    return root if os.path.isfile(os.path.join(root, 'package.xml')) else None


@functools.lru_cache(maxsize=None)
def package_dir():
    """The package's directory as ROS finds it (rospkg over ROS_PACKAGE_PATH): the source directory in a devel
    space, share/handeye_ata in an install space; outside a ROS environment, the checkout this module lies in.
    Looked up once per process (a crawl of ROS_PACKAGE_PATH)."""
    try:
        import rospkg
        return rospkg.RosPack().get_path(PACKAGE)
    except Exception as e:  # rospkg missing, or the package not on ROS_PACKAGE_PATH
        checkout = _checkout_dir()
        if checkout:
            return checkout
        raise NotFound('cannot find the %s package (%s): source the setup.bash of the workspace it is built in'
                       % (PACKAGE, e))


def package_path(path):
    """`path` relative to the package directory unless it is absolute (or empty)."""
    return path if not path or os.path.isabs(path) else os.path.join(package_dir(), path)


def find_executable(name):
    """An executable of the package (a node, tool or script) as `rosrun handeye_ata NAME` finds it."""
    try:
        import roslib.packages
        found = roslib.packages.find_node(PACKAGE, name)
    except Exception:  # not in a ROS environment
        found = None
    if not found:
        raise NotFound('cannot find the %s executable %s (is the workspace built and its setup.bash sourced?)'
                       % (PACKAGE, name))
    return found[0]


def free_port():
    """A TCP port free on localhost now (for a ROS master of one's own)."""
    with socket.socket() as s:
        s.bind(('localhost', 0))
        return s.getsockname()[1]
