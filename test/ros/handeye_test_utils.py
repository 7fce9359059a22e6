"""Helpers shared by the rostests: start and stop the package's nodes as processes (so a test can kill
and restart them), wait for their services and status, and read the files they write. The pose maths and the
package's paths are the package's own (handeye_ata.transforms, handeye_ata.runtime)."""
import os
import signal
import subprocess
import time

import rospy
import yaml

from handeye_ata.runtime import find_executable as find_exe, package_dir, stop_process  # noqa: F401 (for the tests)
from handeye_ata.transforms import pose_error, pose_from_yaml as from_yaml, pose_matrix  # noqa: F401 (for the tests)


class NodeProcess(object):
    """A node started with its private parameters set on the parameter server first."""

    group = False  # the process leads a process group of its own (killed as a whole)

    def __init__(self, exe, name, params, log_dir):
        self.name = name
        if rospy.has_param('/' + name):
            rospy.delete_param('/' + name)
        rospy.set_param('/' + name, params)
        self.log_path = os.path.join(log_dir, '%s.%d.log' % (name, int(time.time() * 1000)))
        self.log = open(self.log_path, 'w')
        env = dict(os.environ, ROSCONSOLE_STDOUT_LINE_BUFFERED='1')  # the log file is complete at any time
        self.proc = subprocess.Popen([find_exe(exe), '__name:=' + name], stdout=self.log, stderr=subprocess.STDOUT,
                                     env=env)

    def alive(self):
        return self.proc.poll() is None

    def kill(self, sig=signal.SIGINT, timeout=10.0):
        stop_process(self.proc, sig, timeout, self.group)
        self.log.close()

    def output(self):
        if not self.log.closed:
            self.log.flush()
        with open(self.log_path) as f:
            return f.read()


def wait_for(predicate, timeout, what, interval=0.05):
    """Polls `predicate` (wall time) until it is true; raises AssertionError naming `what` on timeout."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(interval)
    raise AssertionError('timed out after %.1f s waiting for %s' % (timeout, what))


class StatusWatcher(object):
    def __init__(self, topic):
        from handeye_ata.msg import Status
        self.last = None
        self.sub = rospy.Subscriber(topic, Status, self._cb, queue_size=10)

    def _cb(self, msg):
        self.last = msg

    def wait(self, predicate, timeout, what):
        return wait_for(lambda: self.last is not None and predicate(self.last) and self.last, timeout, what)


def load_yaml(path):
    with open(path) as f:
        return yaml.safe_load(f)


def run(cmd, timeout=120):
    """Runs a command; returns (exit code, combined output)."""
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
    return p.returncode, p.stdout.decode()


class LaunchProcess(NodeProcess):
    """roslaunch of a package launch file with NAME:=VALUE arguments, on the current master;
    kill() stops it and every node it started."""

    group = True

    def __init__(self, launch_file, args, log_dir, name='roslaunch'):
        self.name = name
        self.log_path = os.path.join(log_dir, '%s.%d.log' % (name, int(time.time() * 1000)))
        self.log = open(self.log_path, 'w')
        cmd = ['roslaunch', os.path.join(package_dir(), 'launch', launch_file)] + \
            ['%s:=%s' % kv for kv in args.items()]
        self.proc = subprocess.Popen(cmd, stdout=self.log, stderr=subprocess.STDOUT, start_new_session=True)

    def kill(self, sig=signal.SIGINT, timeout=20.0):
        NodeProcess.kill(self, sig, timeout)


def from_msg(t):
    """4x4 pose of a geometry_msgs/Transform."""
    return pose_matrix([t.translation.x, t.translation.y, t.translation.z],
                       [t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w])
