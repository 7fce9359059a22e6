"""Where the package's files and executables are, in a devel space, an install space or a source checkout; a
free TCP port for a ROS master of one's own; a virtual X server for a headless GUI; and stopping what a tool
started."""
import functools
import os
import signal
import socket
import subprocess
import time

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


def stop_process(p, sig=signal.SIGINT, timeout=20.0, group=True):
    """Stops a child process as a user would (SIGINT by default: roslaunch then stops its nodes and the master it
    started); kills it when it has not exited within `timeout` s: its whole process group when `group` (it was
    started with start_new_session=True), else itself. Nothing to do when it has exited."""
    if p is None or p.poll() is not None:
        return
    p.send_signal(sig)
    try:
        p.wait(timeout)
    except subprocess.TimeoutExpired:
        if group:
            os.killpg(p.pid, signal.SIGKILL)
        else:
            p.kill()
        p.wait()


def interrupt_on_signals():
    """SIGINT and SIGTERM raise KeyboardInterrupt from now on, also when SIGINT was ignored (a tool started in the
    background): the tool's clean-up then stops what it started."""
    def interrupted(signum, frame):
        raise KeyboardInterrupt()
    signal.signal(signal.SIGINT, interrupted)
    signal.signal(signal.SIGTERM, interrupted)


def free_display():
    """A display number no X server uses now (no lock file, no socket), for an Xvfb of one's own."""
    for n in range(90, 200):
        if not os.path.exists('/tmp/.X%d-lock' % n) and not os.path.exists('/tmp/.X11-unix/X%d' % n):
            return n
    raise RuntimeError('no free X display number in :90-:199')


def start_xvfb(size, log_path, timeout=10.0):
    """Starts a virtual X server (Xvfb, Debian package xvfb) with one screen of `size` ('WIDTHxHEIGHT', 24 bits) on a
    free display; returns (process, DISPLAY value) once it accepts clients. Stop it with stop_process, after
    the programs that draw on it. Raises RuntimeError when it does not start."""
    display = free_display()
    with open(log_path, 'w') as log:
        xvfb = subprocess.Popen(['Xvfb', ':%d' % display, '-screen', '0', size + 'x24', '-nolisten', 'tcp'],
                                stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    deadline = time.time() + timeout
    while not os.path.exists('/tmp/.X11-unix/X%d' % display):
        if xvfb.poll() is not None or time.time() > deadline:
            stop_process(xvfb, timeout=5)
            raise RuntimeError('Xvfb did not start (see %s)' % log_path)
        time.sleep(0.1)
    return xvfb, ':%d' % display
